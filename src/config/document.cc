#include "config/document.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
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

[[noreturn]] void FailLimit(const std::string& where, const char* what, size_t limit) {
  throw InputError(where + ": expected at most " + std::to_string(limit) + " " + what +
                   " in one document (a limit that guards reading it), found more");
}

// Text that becomes a JSON string must be UTF-8 (JSON text is checked by its parser; YAML
// scalars and --set words are not): nlohmann refuses to write anything else, error messages
// and hashes included.
bool IsUtf8(const std::string& text) {
  try {
    json(text).dump();
    return true;
  } catch (const json::type_error&) {
    return false;
  }
}

const std::string& Utf8(const std::string& text, const std::string& where) {
  if (!IsUtf8(text)) throw InputError(where + ": expected UTF-8 text, found other bytes");
  return text;
}

// Where a YAML value is, for errors: built only when one is thrown (a document holds up to
// kMaxDocumentValues of them).
using Where = std::function<std::string()>;

// A YAML number beyond a double's range is an error, not infinity (.inf says that).
double ParseYamlDouble(const std::string& text, const Where& where) {
  errno = 0;
  const double value = std::strtod(text.c_str(), nullptr);
  if (errno == ERANGE && std::isinf(value))
    throw InputError(where() + ": number out of range: " + text +
                     " (expected a magnitude below 1.8e308; .inf for infinity)");
  return value;
}

// Plain (unquoted) YAML scalars resolved by the YAML 1.2 core schema.
json PlainScalar(const std::string& text, const Where& where) {
  static const std::regex kInt("[-+]?[0-9]+");
  static const std::regex kFloat("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL")
    return nullptr;
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  if (std::regex_match(text, kInt)) {
    errno = 0;
    const long long value = std::strtoll(text.c_str(), nullptr, 10);
    if (errno != ERANGE) return value;
    return ParseYamlDouble(text, where);
  }
  if (std::regex_match(text, kFloat)) return ParseYamlDouble(text, where);
  if (text == ".inf" || text == "+.inf") return std::numeric_limits<double>::infinity();
  if (text == "-.inf") return -std::numeric_limits<double>::infinity();
  if (text == ".nan") return std::numeric_limits<double>::quiet_NaN();
  return text;
}

// Converts a loaded YAML tree, counting every value it produces: an alias is expanded where it
// is used, so a few lines can stand for billions of values, and an alias of its own ancestor
// for an endless tree.
class YamlConverter {
 public:
  explicit YamlConverter(const std::string& file) : file_(file) {}

  json Convert(const YAML::Node& node, int depth) {
    if (++values_ > kMaxDocumentValues) FailLimit(file_, "values", kMaxDocumentValues);
    if (depth > kMaxDocumentDepth) FailLimit(Line(node), "levels of nesting", kMaxDocumentDepth);
    switch (node.Type()) {
      case YAML::NodeType::Undefined:
      case YAML::NodeType::Null:
        return nullptr;
      case YAML::NodeType::Scalar: {
        const Where where = [&] { return Line(node); };
        if (!IsUtf8(node.Scalar()))
          throw InputError(where() + ": expected UTF-8 text, found other bytes");
        // yaml-cpp tags quoted scalars "!" and plain ones "?".
        if (node.Tag() == "!") return node.Scalar();
        return PlainScalar(node.Scalar(), where);
      }
      case YAML::NodeType::Sequence: {
        json array = json::array();
        for (const auto& element : node) array.push_back(Convert(element, depth + 1));
        return array;
      }
      case YAML::NodeType::Map: {
        json object = json::object();
        for (const auto& entry : node) {
          const std::string key = entry.first.as<std::string>();
          if (!IsUtf8(key))
            throw InputError(Line(entry.first) + ": expected UTF-8 text, found other bytes");
          if (object.contains(key))
            throw InputError(Line(entry.first) + ": duplicate key '" + key + "'");
          object[key] = Convert(entry.second, depth + 1);
        }
        return object;
      }
    }
    return nullptr;
  }

 private:
  std::string Line(const YAML::Node& node) const {
    return file_ + ": line " + std::to_string(node.Mark().line + 1);
  }

  const std::string& file_;
  size_t values_ = 0;
};

// Watches the JSON parser's events: counts values, bounds nesting and refuses a key seen twice
// in one object, naming the key path of what it is parsing.
class JsonGuard {
 public:
  explicit JsonGuard(const std::string& file) : file_(file) {}

  void Observe(json::parse_event_t event, const json& parsed) {
    using Event = json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        Count();
        frames_.push_back({event == Event::object_start, {}, {}, 0});
        if (frames_.size() > static_cast<size_t>(kMaxDocumentDepth))
          FailLimit(file_ + ": " + Path(), "levels of nesting", kMaxDocumentDepth);
        break;
      case Event::key: {
        Frame& frame = frames_.back();
        frame.key = parsed.get<std::string>();
        if (!frame.keys.insert(frame.key).second)
          throw InputError(file_ + ": " + Path() + ": duplicate key '" + frame.key +
                           "' (each key may appear once in an object)");
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        NextElement();
        break;
      case Event::value:
        Count();
        NextElement();
        break;
    }
  }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;
    size_t index;
  };

  void Count() {
    if (++values_ > kMaxDocumentValues) FailLimit(file_, "values", kMaxDocumentValues);
  }
  void NextElement() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  // The key path of the innermost object or array (its parents' current keys and indices).
  std::string Path() const {
    std::string path;
    for (size_t i = 0; i + 1 < frames_.size(); ++i)
      path = frames_[i].object ? JoinKey(path, frames_[i].key)
                               : path + "[" + std::to_string(frames_[i].index) + "]";
    return path.empty() ? "the top level" : path;
  }

  const std::string& file_;
  std::vector<Frame> frames_;
  size_t values_ = 0;
};

// "[json.exception.parse_error.101] parse error at ..." -> "parse error at ...".
std::string WithoutExceptionId(const std::string& message) {
  const auto bracket = message.find("] ");
  return bracket == std::string::npos ? message : message.substr(bracket + 2);
}

// Throws InputError for what the guard refuses and for out-of-range numbers; a syntax error
// returns false (ApplyOverride then takes the text as a plain string).
bool TryParseJson(const std::string& text, const std::string& file, json* parsed,
                  std::string* syntax_error) {
  JsonGuard guard(file);
  try {
    // Comments are allowed: configs say in one what question they answer.
    *parsed = json::parse(
        text,
        [&guard](int, json::parse_event_t event, json& value) {
          guard.Observe(event, value);
          return true;
        },
        /*allow_exceptions=*/true, /*ignore_comments=*/true);
    return true;
  } catch (const json::parse_error& e) {
    *syntax_error = WithoutExceptionId(e.what());
    return false;
  } catch (const json::out_of_range& e) {  // 1e999
    throw InputError(file + ": " + WithoutExceptionId(e.what()) +
                     ": expected a magnitude below 1.8e308");
  }
}

json ParseText(const std::string& text, const std::string& path) {
  if (EndsWith(path, ".yaml") || EndsWith(path, ".yml")) return YamlToJson(text, path);
  if (!EndsWith(path, ".json")) throw InputError(path + ": expected a .json, .yaml or .yml file");
  return ParseJson(text, path);
}

// A document is a regular file of bounded size: not a pipe, a device or a folder.
std::string ReadDocumentFile(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InputError(path + ": no such file");
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path +
                     ": expected a regular file (a config cannot be read from a pipe, "
                     "a device or a folder)");
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxDocumentBytes)
    throw InputError(path + ": expected at most " + std::to_string(kMaxDocumentBytes >> 20) +
                     " MiB, found " + std::to_string(size >> 20) + " MiB");
  return ReadFile(path);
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
  const std::string text = ReadDocumentFile(path);  // first: it says what a pipe is
  std::error_code ec;
  const std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
  if (ec) throw InputError(path + ": cannot resolve this path: " + ec.message());
  if (loading->count(canonical))
    throw InputError(path + ": extends: cycle, this file extends itself");
  loading->insert(canonical);
  json root = ParseText(text, path);
  if (!root.is_object()) throw InputError(path + ": expected an object at the top level");

  Document document;
  document.path = path;
  auto extends = root.find("extends");
  if (extends != root.end()) {
    if (!extends->is_string())
      throw InputError(path + ": extends: expected a file name (string), found " + extends->dump());
    const std::string base_path = ResolvePath(ParentFolder(path), extends->get<std::string>());
    if (!FileExists(base_path)) throw InputError(path + ": extends: no such file " + base_path);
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

// Levels of objects and arrays in `value` (0 for a scalar); `value` is within the limits.
size_t JsonDepth(const json& value) {
  size_t deepest = 0;
  if (value.is_structured())
    for (const json& child : value) deepest = std::max(deepest, JsonDepth(child));
  return value.is_structured() ? deepest + 1 : 0;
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
      // No list holds a billion items: a longer index is out of range, not a conversion error.
      if (digits.size() > 9)
        throw InputError("--set: " + assignment + ": item " + digits + " is out of range");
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

json ParseJson(const std::string& text, const std::string& file_for_errors) {
  json parsed;
  std::string syntax_error;
  if (!TryParseJson(text, file_for_errors, &parsed, &syntax_error))
    throw InputError(file_for_errors + ": " + syntax_error);
  return parsed;
}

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
    return YamlConverter(file_for_errors).Convert(node, 0);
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
  std::string syntax_error;
  if (!TryParseJson(text, "--set " + key_path, &value, &syntax_error))
    value = Utf8(text, "--set " + key_path);  // a bare word: a string
  const std::vector<KeyStep> steps = ParseKeyPath(Utf8(key_path, "--set"), assignment);
  if (steps.size() + JsonDepth(value) > static_cast<size_t>(kMaxDocumentDepth))
    throw InputError("--set: " + key_path + ": expected at most " +
                     std::to_string(kMaxDocumentDepth) + " levels of nesting, found more");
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
