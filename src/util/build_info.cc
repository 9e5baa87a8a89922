#include "util/build_info.h"

#include <unistd.h>

#include <ctime>

#include "evalrun_build_config.h"

namespace evalrun {

const BuildInfo& GetBuildInfo() {
  static const BuildInfo info{EVALRUN_VERSION, EVALRUN_GIT_REVISION, EVALRUN_BUILD_TYPE,
                              EVALRUN_COMPILER};
  return info;
}

std::string HostName() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

std::string UtcNowIso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

}  // namespace evalrun
