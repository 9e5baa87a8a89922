#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace evalrun {

// Thrown by an options struct's Check() (and by custom parsers): `key` relative to the struct
// being checked ("" for the struct itself), `message` "expected ..., found ...". The config
// reader turns it into "FILE: full.key.path: message".
class OptionError : public std::runtime_error {
 public:
  OptionError(std::string key, const std::string& message)
      : std::runtime_error(message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Each throws OptionError(key, "expected ..., found <value>") when the value is out of bounds.
void CheckRange(const char* key, double value, double min, double max);
void CheckPositive(const char* key, double value);
void CheckNotEmpty(const char* key, const std::string& value);
// A name that becomes one component of an output path (an experiment name, a row label, an
// object id): non-empty, at most 200 bytes, no '/', '\\' or control characters, not "." or
// "..", so no file it names can land outside the results folder.
void CheckFileName(const char* key, const std::string& value);

}  // namespace evalrun
