#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace evalrun {

// A config or manifest tree loaded from JSON or YAML, plus where each value came from, so an
// error can name the file that set the offending key even through `extends` and `--set`.
struct Document {
  nlohmann::json root;
  std::string path;                            // the file that was loaded
  std::map<std::string, std::string> origins;  // key path ("a.b[2].c") -> file or "--set"

  // The file that set `key_path` (its longest recorded prefix), or `path`.
  const std::string& OriginOf(const std::string& key_path) const;
};

// What one document may hold, checked while it is read. A config written by people nests a
// few levels and holds hundreds of values; these stop a hostile or broken file (a YAML alias
// "billion laughs", JSON nested 30,000 deep) long before it exhausts memory or the stack. They
// are fixed rather than config keys because they guard the reading of the config itself.
inline constexpr int kMaxDocumentDepth = 64;               // nested objects and arrays
inline constexpr size_t kMaxDocumentValues = 1000000;      // after YAML aliases are expanded
inline constexpr uintmax_t kMaxDocumentBytes = 64u << 20;  // of one file

// Parses JSON text (comments allowed) within the limits above. Syntax errors, duplicate keys
// and numbers beyond a double's range throw InputError "FILE: ..." (naming the key path).
nlohmann::json ParseJson(const std::string& text, const std::string& file_for_errors);

// Loads `path` by its extension (.json, .yaml, .yml). A top-level `extends: other.json` (path
// relative to this file) loads that file first and merges this one over it: objects merge key
// by key, everything else (arrays too) is replaced. Cycles are errors. Syntax errors throw
// InputError "FILE: line L: ...".
Document LoadDocument(const std::string& path);

// Applies "key.path=value" (as given to --set). The value is parsed as JSON when it is valid
// JSON (numbers, true, [1,2], {"a":1}, "quoted"), else taken as a plain string. Array elements
// are addressed as key[2]. Throws InputError "--set: ..." when malformed.
void ApplyOverride(const std::string& assignment, Document* document);

// Parses YAML text into JSON values: plain scalars become null/bool/int/float where YAML 1.2
// core schema says so, quoted scalars stay strings; within the limits above (aliases count
// once per use). Exposed for the manifest loader and tests.
nlohmann::json YamlToJson(const std::string& text, const std::string& file_for_errors);

// "a.b[2]" + "c" -> "a.b[2].c"; with an empty prefix, just "c".
std::string JoinKey(const std::string& prefix, const std::string& key);

}  // namespace evalrun
