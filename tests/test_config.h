#pragma once

// Test configs written as a base JSON object plus `extra`, the text of more members
// (", \"key\": value, ..."). A config may not name a key twice, so the extra members replace
// the base's of the same name, as a person editing the file would.

#include <string>

#include <nlohmann/json.hpp>

namespace evalrun {

inline std::string WithMembers(const std::string& base, const std::string& extra) {
  nlohmann::json config = nlohmann::json::parse(base);
  const size_t comma = extra.find(',');
  if (comma != std::string::npos) {
    const nlohmann::json more = nlohmann::json::parse("{" + extra.substr(comma + 1) + "}");
    for (auto it = more.begin(); it != more.end(); ++it) config[it.key()] = it.value();
  }
  return config.dump(1);
}

}  // namespace evalrun
