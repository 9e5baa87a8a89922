#pragma once

#include <stdexcept>
#include <string>

namespace evalrun {

// Bad user input: a config, a manifest, a model file, a command-line value.
// The message is one line, "FILE: key.path: expected X, found Y"; the CLI prints it and exits 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitCheckFailed = 1;
inline constexpr int kExitBadInput = 2;

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);
}  // namespace internal

}  // namespace evalrun

// A broken internal invariant (a bug, not bad input): throws std::logic_error.
#define EVALRUN_CHECK(condition, message)                                                \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      ::evalrun::internal::ThrowCheckFailure(__FILE__, __LINE__, #condition, (message)); \
    }                                                                                    \
  } while (false)
