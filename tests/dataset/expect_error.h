#pragma once

#include <functional>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "util/error.h"

namespace evalrun::testing {

// The message of the InputError `run` throws ("" and a test failure if it throws nothing or
// something else: bad input must never surface as a crash or a logic_error).
inline std::string InputErrorOf(const std::function<void()>& run) {
  try {
    run();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, got none";
  return "";
}

// An InputError whose single-line message contains every one of `parts`.
inline void ExpectInputError(const std::function<void()>& run,
                             std::initializer_list<std::string> parts) {
  const std::string message = InputErrorOf(run);
  EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
  for (const auto& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' missing in: " << message;
}

}  // namespace evalrun::testing
