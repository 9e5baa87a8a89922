#pragma once

// Typed options from config trees, by one declaration per struct:
//
//   struct CameraOptions {
//     int width = 640;
//     template <class V> void VisitFields(V& v) {
//       v("width", width, "image width in pixels");
//     }
//     void Check() const { CheckRange("width", width, 1, 16384); }
//   };
//
// The same VisitFields drives reading (FieldReader: wrong types and unknown keys are errors
// naming file and key path), writing (FieldWriter: the resolved config of manifest.json) and
// documentation (FieldDocs: `evalrun list options`). Check() throws OptionError with a key
// relative to the struct; the reader prefixes the path and the file.

#include <array>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "config/check.h"
#include "config/document.h"
#include "util/error.h"

namespace evalrun {

// A short rendering of a JSON value for error messages: 42, "text", an array of 3, an object.
std::string DescribeJson(const nlohmann::json& value);

template <typename E>
using Choices = std::initializer_list<std::pair<const char*, E>>;

namespace fields_internal {

struct ProbeVisitor {
  template <typename... A>
  void operator()(A&&...) {}
};

template <typename T, typename = void>
struct HasVisitFields : std::false_type {};
template <typename T>
struct HasVisitFields<
    T, std::void_t<decltype(std::declval<T&>().VisitFields(std::declval<ProbeVisitor&>()))>>
    : std::true_type {};

template <typename T, typename = void>
struct HasCheck : std::false_type {};
template <typename T>
struct HasCheck<T, std::void_t<decltype(std::declval<const T&>().Check())>> : std::true_type {};

template <typename T>
struct IsVector : std::false_type {};
template <typename T, typename A>
struct IsVector<std::vector<T, A>> : std::true_type {};

template <typename T>
std::string TypeName();

}  // namespace fields_internal

// Reads one struct from a JSON object node.
class FieldReader {
 public:
  FieldReader(const Document& document, const nlohmann::json& node, std::string path)
      : document_(document), node_(node), path_(std::move(path)) {
    if (!node_.is_object()) Fail(path_, "expected an object", node_);
  }

  template <typename T>
  void operator()(const char* key, T& value, const char* /*doc*/) {
    seen_.insert(key);
    auto it = node_.find(key);
    if (it == node_.end() || it->is_null()) return;  // keep the default
    Read(*it, JoinKey(path_, key), &value);
  }

  template <typename E>
  void operator()(const char* key, E& value, const char* /*doc*/, Choices<E> choices) {
    seen_.insert(key);
    auto it = node_.find(key);
    if (it == node_.end() || it->is_null()) return;
    const std::string full = JoinKey(path_, key);
    std::string names;
    for (const auto& [name, choice] : choices) {
      if (it->is_string() && it->get<std::string>() == name) {
        value = choice;
        return;
      }
      names += names.empty() ? name : std::string(", ") + name;
    }
    Fail(full, "expected one of " + names, *it);
  }

  // Unknown keys are errors (a typo must not silently fall back to a default).
  void RejectUnknownKeys() const;

  [[noreturn]] void Fail(const std::string& key_path, const std::string& expected,
                         const nlohmann::json& found) const;
  [[noreturn]] void FailMessage(const std::string& key_path, const std::string& message) const;

  const Document& document() const { return document_; }

  // Reads `node` at `key_path` into any supported type.
  template <typename T>
  void Read(const nlohmann::json& node, const std::string& key_path, T* out) const {
    using fields_internal::HasVisitFields;
    using fields_internal::IsVector;
    if constexpr (std::is_same_v<T, bool>) {
      if (!node.is_boolean()) Fail(key_path, "expected true or false", node);
      *out = node.get<bool>();
    } else if constexpr (std::is_integral_v<T>) {
      if (!node.is_number_integer()) Fail(key_path, "expected an integer", node);
      if constexpr (std::is_unsigned_v<T>) {
        if (node.is_number_integer() && !node.is_number_unsigned() && node.get<int64_t>() < 0)
          Fail(key_path, "expected a non-negative integer", node);
        *out = node.get<T>();
      } else {
        *out = node.get<T>();
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!node.is_number()) Fail(key_path, "expected a number", node);
      *out = node.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!node.is_string()) Fail(key_path, "expected a string", node);
      *out = node.get<std::string>();
    } else if constexpr (std::is_same_v<T, nlohmann::json>) {
      *out = node;  // parsed by the owner, which reports its own errors via OptionError
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      if (!node.is_array() || node.size() != 3) Fail(key_path, "expected [x, y, z]", node);
      for (int i = 0; i < 3; ++i)
        Read(node[i], key_path + "[" + std::to_string(i) + "]", &(*out)[i]);
    } else if constexpr (std::is_same_v<T, std::array<uint8_t, 3>>) {
      if (!node.is_array() || node.size() != 3)
        Fail(key_path, "expected [r, g, b] in 0..255", node);
      for (int i = 0; i < 3; ++i) {
        if (!node[i].is_number_integer() || node[i].get<int64_t>() < 0 ||
            node[i].get<int64_t>() > 255)
          Fail(key_path + "[" + std::to_string(i) + "]", "expected an integer in 0..255", node[i]);
        (*out)[i] = static_cast<uint8_t>(node[i].get<int>());
      }
    } else if constexpr (IsVector<T>::value) {
      if (!node.is_array()) Fail(key_path, "expected a list", node);
      out->clear();
      out->resize(node.size());
      for (size_t i = 0; i < node.size(); ++i)
        Read(node[i], key_path + "[" + std::to_string(i) + "]", &(*out)[i]);
    } else if constexpr (HasVisitFields<T>::value) {
      FieldReader nested(document_, node, key_path);
      out->VisitFields(nested);
      nested.RejectUnknownKeys();
      nested.RunCheck(*out);
    } else {
      static_assert(HasVisitFields<T>::value, "unsupported option field type");
    }
  }

  template <typename T>
  void RunCheck(const T& value) const {
    if constexpr (fields_internal::HasCheck<T>::value) {
      try {
        value.Check();
      } catch (const OptionError& e) {
        FailMessage(JoinKey(path_, e.key()), e.what());
      }
    }
  }

 private:
  const Document& document_;
  const nlohmann::json& node_;
  std::string path_;
  std::set<std::string> seen_;
};

// Reads a whole struct from `node` (the document root when omitted); throws InputError.
template <typename T>
void ReadOptions(const Document& document, const nlohmann::json& node, const std::string& path,
                 T* out) {
  FieldReader reader(document, node, path);
  reader.Read(node, path, out);
}
template <typename T>
T ReadOptions(const Document& document) {
  T value;
  ReadOptions(document, document.root, "", &value);
  return value;
}

// Writes a struct as JSON, every field included (defaults too): the resolved config.
class FieldWriter {
 public:
  template <typename T>
  void operator()(const char* key, T& value, const char* /*doc*/) {
    out_[key] = Write(value);
  }
  template <typename E>
  void operator()(const char* key, E& value, const char* /*doc*/, Choices<E> choices) {
    for (const auto& [name, choice] : choices)
      if (choice == value) out_[key] = name;
  }
  nlohmann::json& result() { return out_; }

  template <typename T>
  static nlohmann::json Write(T& value) {
    using fields_internal::HasVisitFields;
    using fields_internal::IsVector;
    if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      return nlohmann::json::array({value.x(), value.y(), value.z()});
    } else if constexpr (IsVector<T>::value) {
      nlohmann::json array = nlohmann::json::array();
      for (auto& element : value) array.push_back(Write(element));
      return array;
    } else if constexpr (HasVisitFields<T>::value) {
      FieldWriter writer;
      writer.out_ = nlohmann::json::object();
      value.VisitFields(writer);
      return writer.out_;
    } else {
      return nlohmann::json(value);
    }
  }

 private:
  nlohmann::json out_ = nlohmann::json::object();
};

template <typename T>
nlohmann::json WriteOptions(const T& value) {
  T copy = value;  // VisitFields takes non-const references
  return FieldWriter::Write(copy);
}

// One documented option: key path, type, default value (as JSON text) and its doc line.
struct FieldDoc {
  std::string key;
  std::string type;
  std::string default_value;
  std::string doc;
};

// Collects the documentation of a struct's fields, recursing into nested structs (and into
// the element type of lists of structs, shown as key[]).
class FieldDocs {
 public:
  explicit FieldDocs(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <typename T>
  void operator()(const char* key, T& value, const char* doc) {
    using fields_internal::HasVisitFields;
    using fields_internal::IsVector;
    const std::string path = JoinKey(prefix_, key);
    if constexpr (HasVisitFields<T>::value) {
      rows_.push_back({path, "object", "", doc});
      FieldDocs nested(path);
      value.VisitFields(nested);
      rows_.insert(rows_.end(), nested.rows_.begin(), nested.rows_.end());
    } else if constexpr (IsVector<T>::value) {
      using Element = typename T::value_type;
      if constexpr (HasVisitFields<Element>::value) {
        rows_.push_back({path, "list of objects", FieldWriter::Write(value).dump(), doc});
        Element element{};
        FieldDocs nested(path + "[]");
        element.VisitFields(nested);
        rows_.insert(rows_.end(), nested.rows_.begin(), nested.rows_.end());
      } else {
        rows_.push_back({path, "list", FieldWriter::Write(value).dump(), doc});
      }
    } else {
      rows_.push_back(
          {path, fields_internal::TypeName<T>(), FieldWriter::Write(value).dump(), doc});
    }
  }
  template <typename E>
  void operator()(const char* key, E& value, const char* doc, Choices<E> choices) {
    std::string names, current;
    for (const auto& [name, choice] : choices) {
      names += names.empty() ? name : std::string("|") + name;
      if (choice == value) current = std::string("\"") + name + "\"";
    }
    rows_.push_back({JoinKey(prefix_, key), names, current, doc});
  }
  const std::vector<FieldDoc>& rows() const { return rows_; }

 private:
  std::string prefix_;
  std::vector<FieldDoc> rows_;
};

template <typename T>
std::vector<FieldDoc> DocumentOptions(const std::string& prefix = "") {
  T value{};
  FieldDocs docs(prefix);
  value.VisitFields(docs);
  return docs.rows();
}

namespace fields_internal {
template <typename T>
std::string TypeName() {
  if constexpr (std::is_same_v<T, bool>)
    return "bool";
  else if constexpr (std::is_integral_v<T>)
    return "integer";
  else if constexpr (std::is_floating_point_v<T>)
    return "number";
  else if constexpr (std::is_same_v<T, std::string>)
    return "string";
  else if constexpr (std::is_same_v<T, Eigen::Vector3d>)
    return "[x, y, z]";
  else if constexpr (std::is_same_v<T, std::array<uint8_t, 3>>)
    return "[r, g, b]";
  else
    return "value";
}
}  // namespace fields_internal

// A registry entry's config object: the "type" key that selected it beside that type's own
// options, read as one struct so that an unknown key is reported against every known one
// (descriptors, perturbations and pipelines in descriptors[] are all read this way).
template <typename Options>
struct TypedOptions {
  std::string type;
  Options options;

  template <class V>
  void VisitFields(V& v) {
    v("type", type, "the registry type");
    options.VisitFields(v);
  }
  void Check() const { options.Check(); }
};

}  // namespace evalrun
