#include "config/document.h"

#include <cmath>
#include <filesystem>
#include <regex>
#include <set>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

using nlohmann::json;

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Plain (unquoted) YAML scalars resolved by the YAML 1.2 core schema.
json PlainScalar(const std::string& text) {
  static const std::regex kInt("[-+]?[0-9]+");
  static const std::regex kFloat("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL")
    return nullptr;
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  if (std::regex_match(text, kInt)) {
    try {
      return std::stoll(text);
    } catch (const std::out_of_range&) {
      return std::stod(text);
    }
  }
  if (std::regex_match(text, kFloat)) return std::stod(text);
  if (text == ".inf" || text == "+.inf") return std::numeric_limits<double>::infinity();
  if (text == "-.inf") return -std::numeric_limits<double>::infinity();
  if (text == ".nan") return std::numeric_limits<double>::quiet_NaN();
  return text;
}

json YamlNodeToJson(const YAML::Node& node, const std::string& file) {
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      return nullptr;
    case YAML::NodeType::Scalar:
      // yaml-cpp tags quoted scalars "!" and plain ones "?".
      if (node.Tag() == "!") return node.Scalar();
      return PlainScalar(node.Scalar());
    case YAML::NodeType::Sequence: {
      json array = json::array();
      for (const auto& element : node) array.push_back(YamlNodeToJson(element, file));
      return array;
    }
    case YAML::NodeType::Map: {
      json object = json::object();
      for (const auto& entry : node) {
        const std::string key = entry.first.as<std::string>();
        if (object.contains(key))
          throw InputError(file + ": line " + std::to_string(entry.first.Mark().line + 1) +
                           ": duplicate key '" + key + "'");
        object[key] = YamlNodeToJson(entry.second, file);
      }
      return object;
    }
  }
  return nullptr;
}

json ParseText(const std::string& text, const std::string& path) {
  if (EndsWith(path, ".yaml") || EndsWith(path, ".yml")) return YamlToJson(text, path);
  if (!EndsWith(path, ".json")) throw InputError(path + ": expected a .json, .yaml or .yml file");
  try {
    // Comments are allowed: configs say in one what question they answer.
    return json::parse(text, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    std::string message = e.what();
    const auto bracket = message.find("] ");
    if (bracket != std::string::npos) message = message.substr(bracket + 2);
    throw InputError(path + ": " + message);
  }
}

void RecordOrigins(const json& node, const std::string& key_path, const std::string& file,
                   std::map<std::string, std::string>* origins) {
  (*origins)[key_path] = file;
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it)
      RecordOrigins(it.value(), JoinKey(key_path, it.key()), file, origins);
  } else if (node.is_array()) {
    for (size_t i = 0; i < node.size(); ++i)
      RecordOrigins(node[i], key_path + "[" + std::to_string(i) + "]", file, origins);
  }
}

// Objects merge key by key; any other value replaces what was there.
void MergeInto(const json& overlay, json* base) {
  if (!overlay.is_object() || !base->is_object()) {
    *base = overlay;
    return;
  }
  for (auto it = overlay.begin(); it != overlay.end(); ++it) {
    auto found = base->find(it.key());
    if (found == base->end() || !found->is_object() || !it.value().is_object()) {
      (*base)[it.key()] = it.value();
    } else {
      MergeInto(it.value(), &*found);
    }
  }
}

// Drops recorded origins under `key_path` (a replaced array or scalar), keeping `key_path`.
void ForgetOriginsBelow(const std::string& key_path, std::map<std::string, std::string>* origins) {
  for (auto it = origins->lower_bound(key_path); it != origins->end();) {
    const std::string& key = it->first;
    if (key.compare(0, key_path.size(), key_path) != 0) break;
    const bool below = key.size() > key_path.size() &&
                       (key[key_path.size()] == '.' || key[key_path.size()] == '[');
    if (below && !key_path.empty()) {
      it = origins->erase(it);
    } else {
      ++it;
    }
  }
}

void RecordOverlayOrigins(const json& overlay, const json& base_before, const std::string& key_path,
                          const std::string& file, std::map<std::string, std::string>* origins) {
  if (overlay.is_object() && base_before.is_object()) {
    for (auto it = overlay.begin(); it != overlay.end(); ++it) {
      const std::string child = JoinKey(key_path, it.key());
      auto found = base_before.find(it.key());
      RecordOverlayOrigins(it.value(), found == base_before.end() ? json() : *found, child, file,
                           origins);
    }
    return;
  }
  ForgetOriginsBelow(key_path, origins);
  RecordOrigins(overlay, key_path, file, origins);
}

Document LoadWithExtends(const std::string& path, std::set<std::string>* loading) {
  const std::string canonical = std::filesystem::weakly_canonical(path).string();
  if (loading->count(canonical))
    throw InputError(path + ": extends: cycle, this file extends itself");
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  loading->insert(canonical);
  json root = ParseText(ReadFile(path), path);
  if (!root.is_object()) throw InputError(path + ": expected an object at the top level");

  Document document;
  document.path = path;
  auto extends = root.find("extends");
  if (extends != root.end()) {
    if (!extends->is_string())
      throw InputError(path + ": extends: expected a file name (string), found " + extends->dump());
    const std::string base_path = ResolvePath(ParentFolder(path), extends->get<std::string>());
    if (!std::filesystem::exists(base_path))
      throw InputError(path + ": extends: no such file " + base_path);
    Document base = LoadWithExtends(base_path, loading);
    root.erase(extends);
    document.root = std::move(base.root);
    document.origins = std::move(base.origins);
    RecordOverlayOrigins(root, document.root, "", path, &document.origins);
    MergeInto(root, &document.root);
  } else {
    document.root = std::move(root);
    RecordOrigins(document.root, "", path, &document.origins);
  }
  document.origins[""] = path;
  loading->erase(canonical);
  return document;
}

struct KeyStep {
  std::string key;  // empty for an index step
  size_t index = 0;
};

std::vector<KeyStep> ParseKeyPath(const std::string& key_path, const std::string& assignment) {
  std::vector<KeyStep> steps;
  size_t i = 0;
  auto fail = [&assignment]() {
    throw InputError("--set: " + assignment +
                     ": expected key.path=value (keys separated by '.', list items as key[2])");
  };
  while (i < key_path.size()) {
    size_t end = key_path.find_first_of(".[", i);
    if (end == std::string::npos) end = key_path.size();
    if (end == i) fail();
    steps.push_back({key_path.substr(i, end - i), 0});
    i = end;
    while (i < key_path.size() && key_path[i] == '[') {
      const size_t close = key_path.find(']', i);
      if (close == std::string::npos || close == i + 1) fail();
      const std::string digits = key_path.substr(i + 1, close - i - 1);
      if (digits.find_first_not_of("0123456789") != std::string::npos) fail();
      steps.push_back({"", std::stoul(digits)});
      i = close + 1;
    }
    if (i < key_path.size()) {
      if (key_path[i] != '.') fail();
      ++i;
      if (i == key_path.size()) fail();
    }
  }
  if (steps.empty()) fail();
  return steps;
}

}  // namespace

const std::string& Document::OriginOf(const std::string& key_path) const {
  std::string key = key_path;
  for (;;) {
    auto it = origins.find(key);
    if (it != origins.end()) return it->second;
    if (key.empty()) return path;
    const size_t cut = key.find_last_of(".[");
    key = cut == std::string::npos ? "" : key.substr(0, cut);
  }
}

std::string JoinKey(const std::string& prefix, const std::string& key) {
  if (prefix.empty()) return key;
  if (key.empty()) return prefix;
  return prefix + "." + key;
}

json YamlToJson(const std::string& text, const std::string& file_for_errors) {
  try {
    const YAML::Node node = YAML::Load(text);
    return YamlNodeToJson(node, file_for_errors);
  } catch (const YAML::Exception& e) {
    throw InputError(file_for_errors + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

Document LoadDocument(const std::string& path) {
  std::set<std::string> loading;
  return LoadWithExtends(path, &loading);
}

void ApplyOverride(const std::string& assignment, Document* document) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    throw InputError("--set: " + assignment + ": expected key.path=value");
  const std::string key_path = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  json value;
  try {
    value = json::parse(text);
  } catch (const json::parse_error&) {
    value = text;  // a bare word: a string
  }
  const std::vector<KeyStep> steps = ParseKeyPath(key_path, assignment);
  json* node = &document->root;
  std::string walked;
  for (const KeyStep& step : steps) {
    if (!step.key.empty()) {
      if (node->is_null()) *node = json::object();
      if (!node->is_object())
        throw InputError("--set: " + key_path + ": " + (walked.empty() ? "the root" : walked) +
                         " is not an object");
      node = &(*node)[step.key];
      walked = JoinKey(walked, step.key);
    } else {
      if (!node->is_array() || step.index > node->size())
        throw InputError("--set: " + key_path + ": " + walked + " has no item " +
                         std::to_string(step.index) + " (it holds " +
                         std::to_string(node->is_array() ? node->size() : 0) + ")");
      if (step.index == node->size()) node->push_back(nullptr);
      node = &(*node)[step.index];
      walked += "[" + std::to_string(step.index) + "]";
    }
  }
  *node = value;
  ForgetOriginsBelow(walked, &document->origins);
  RecordOrigins(*node, walked, "--set", &document->origins);
}

}  // namespace evalrun
