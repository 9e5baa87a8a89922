#pragma once

#include <string>

namespace evalrun {

// What built this binary, for manifest.json and cache keys.
struct BuildInfo {
  std::string version;       // project version, e.g. "0.1.0"
  std::string git_revision;  // short hash at configure time, or "unknown"
  std::string build_type;    // Release, Debug, ...
  std::string compiler;      // e.g. "GNU 12.2.0"
};
const BuildInfo& GetBuildInfo();

// The host name, for manifest.json.
std::string HostName();

// Current UTC time as ISO 8601 ("2026-12-13T01:02:03Z").
std::string UtcNowIso8601();

}  // namespace evalrun
