#include "config/fields.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace evalrun {

std::string DescribeJson(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case nlohmann::json::value_t::string:
      return value.dump();
    case nlohmann::json::value_t::array:
      return "a list of " + std::to_string(value.size());
    case nlohmann::json::value_t::object:
      return "an object";
    default:
      return value.dump();
  }
}

void CheckRange(const char* key, double value, double min, double max) {
  if (!(value >= min && value <= max))
    throw OptionError(key, fmt::format("expected a value in [{}, {}], found {}", min, max, value));
}

void CheckPositive(const char* key, double value) {
  if (!(value > 0) || !std::isfinite(value))
    throw OptionError(key, fmt::format("expected a positive number, found {}", value));
}

void CheckNotEmpty(const char* key, const std::string& value) {
  if (value.empty()) throw OptionError(key, "expected a non-empty string, found \"\"");
}

void CheckFileName(const char* key, const std::string& value) {
  const bool control = std::any_of(value.begin(), value.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  if (value.empty() || value.size() > 200 || value == "." || value == ".." || control ||
      value.find_first_of("/\\") != std::string::npos)
    throw OptionError(
        key,
        "expected a name usable as a file name (1-200 bytes, no '/', '\\' or "
        "control characters, not \".\" or \"..\"), found " +
            nlohmann::json(value).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

void FieldReader::RejectUnknownKeys() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (seen_.count(it.key())) continue;
    std::string known;
    for (const auto& key : seen_) known += known.empty() ? key : ", " + key;
    FailMessage(JoinKey(path_, it.key()), "unknown key (known here: " + known + ")");
  }
}

void FieldReader::Fail(const std::string& key_path, const std::string& expected,
                       const nlohmann::json& found) const {
  FailMessage(key_path, expected + ", found " + DescribeJson(found));
}

void FieldReader::FailMessage(const std::string& key_path, const std::string& message) const {
  throw InputError(document_.OriginOf(key_path) + ": " +
                   (key_path.empty() ? "(top level)" : key_path) + ": " + message);
}

}  // namespace evalrun
