#include "util/error.h"

namespace evalrun::internal {

void ThrowCheckFailure(const char* file, int line, const char* condition,
                       const std::string& message) {
  throw std::logic_error(std::string(file) + ":" + std::to_string(line) +
                         ": check failed: " + condition + (message.empty() ? "" : ": " + message));
}

}  // namespace evalrun::internal
