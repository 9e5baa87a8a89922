#pragma once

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
// core schema says so, quoted scalars stay strings. Exposed for the manifest loader and tests.
nlohmann::json YamlToJson(const std::string& text, const std::string& file_for_errors);

// "a.b[2]" + "c" -> "a.b[2].c"; with an empty prefix, just "c".
std::string JoinKey(const std::string& prefix, const std::string& key);

}  // namespace evalrun
