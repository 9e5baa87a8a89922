#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dataset/mesh_ops.h"
#include "dataset/model_files.h"
#include "dataset/text_scan.h"
#include "util/error.h"
#include "util/files.h"

namespace evalrun {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool ParsePlyType(std::string_view name, PlyType* type) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kNames) {
    if (name == n) {
      *type = t;
      return true;
    }
  }
  return false;
}

size_t SizeOf(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool IsFloat(PlyType type) { return type == PlyType::kFloat32 || type == PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct EndOfData {};
struct BadToken {
  std::string token;
};

// Values of the body in file order, as doubles (exact for every PLY integer type).
class ValueReader {
 public:
  ValueReader(PlyFormat format, std::string_view body) : format_(format), body_(body) {}

  double Next(PlyType type) {
    if (format_ == PlyFormat::kAscii) return NextAscii();
    const size_t size = SizeOf(type);
    if (position_ + size > body_.size()) throw EndOfData{};
    unsigned char bytes[8];
    std::memcpy(bytes, body_.data() + position_, size);
    position_ += size;
    const bool file_little = format_ == PlyFormat::kBinaryLittleEndian;
    const bool host_little = IsHostLittleEndian();
    if (file_little != host_little) std::reverse(bytes, bytes + size);
    switch (type) {
      case PlyType::kInt8:
        return static_cast<int8_t>(bytes[0]);
      case PlyType::kUint8:
        return bytes[0];
      case PlyType::kInt16:
        return Load<int16_t>(bytes);
      case PlyType::kUint16:
        return Load<uint16_t>(bytes);
      case PlyType::kInt32:
        return Load<int32_t>(bytes);
      case PlyType::kUint32:
        return Load<uint32_t>(bytes);
      case PlyType::kFloat32:
        return Load<float>(bytes);
      case PlyType::kFloat64:
        return Load<double>(bytes);
    }
    return 0;
  }

  size_t remaining_bytes() const { return body_.size() - position_; }

 private:
  static bool IsHostLittleEndian() {
    const uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    return first == 1;
  }
  template <typename T>
  static T Load(const unsigned char* bytes) {
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  double NextAscii() {
    while (position_ < body_.size() && std::isspace(static_cast<unsigned char>(body_[position_])))
      ++position_;
    if (position_ >= body_.size()) throw EndOfData{};
    const size_t start = position_;
    while (position_ < body_.size() && !std::isspace(static_cast<unsigned char>(body_[position_])))
      ++position_;
    double value;
    const std::string_view token = body_.substr(start, position_ - start);
    if (!ParseNumber(token, &value)) throw BadToken{std::string(token)};
    return value;
  }

  PlyFormat format_;
  std::string_view body_;
  size_t position_ = 0;
};

struct Header {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;
};

Header ParseHeader(const std::string& path, const std::string& text) {
  LineScanner scanner(text);
  std::string_view line;
  if (!scanner.Next(&line) || Trim(line) != "ply")
    throw InputError(path + ": not a PLY file (the first line is not 'ply')");
  Header header;
  bool has_format = false;
  std::vector<std::string_view> tokens;
  while (true) {
    if (!scanner.Next(&line)) throw InputError(path + ": truncated header (no end_header line)");
    const int n = scanner.line_number();
    SplitBlanks(line, &tokens);
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    if (tokens[0] == "end_header") break;
    if (tokens[0] == "format") {
      if (tokens.size() < 2)
        throw InputError(fmt::format("{}: line {}: format without a type", path, n));
      if (tokens[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (tokens[1] == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (tokens[1] == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        throw InputError(fmt::format("{}: line {}: unknown PLY format '{}'", path, n, tokens[1]));
      }
      has_format = true;
    } else if (tokens[0] == "element") {
      PlyElement element;
      if (tokens.size() != 3 || !ParseNumber(tokens[2], &element.count))
        throw InputError(
            fmt::format("{}: line {}: expected 'element NAME COUNT', found '{}'", path, n, line));
      element.name = std::string(tokens[1]);
      header.elements.push_back(element);
    } else if (tokens[0] == "property") {
      if (header.elements.empty())
        throw InputError(fmt::format("{}: line {}: property before any element", path, n));
      PlyProperty property;
      const bool ok = tokens.size() >= 3 &&
                      (tokens[1] == "list"
                           ? tokens.size() == 5 && ParsePlyType(tokens[2], &property.count_type) &&
                                 ParsePlyType(tokens[3], &property.type)
                           : tokens.size() == 3 && ParsePlyType(tokens[1], &property.type));
      if (!ok)
        throw InputError(
            fmt::format("{}: line {}: expected 'property TYPE NAME' or 'property "
                        "list COUNT_TYPE TYPE NAME', found '{}'",
                        path, n, line));
      property.is_list = tokens[1] == "list";
      property.name = std::string(tokens.back());
      header.elements.back().properties.push_back(property);
    } else {
      throw InputError(fmt::format("{}: line {}: unknown header line '{}'", path, n, line));
    }
  }
  if (!has_format) throw InputError(path + ": PLY header without a format line");
  header.body_offset = scanner.position();
  return header;
}

int FindProperty(const PlyElement& element, std::initializer_list<const char*> names) {
  for (size_t i = 0; i < element.properties.size(); ++i)
    for (const char* name : names)
      if (element.properties[i].name == name) return static_cast<int>(i);
  return -1;
}

uint8_t ToColorByte(double value, PlyType type) {
  const double scaled = IsFloat(type) ? value * 255 : value;
  return static_cast<uint8_t>(std::lround(std::clamp(scaled, 0.0, 255.0)));
}

}  // namespace

Mesh LoadPly(const std::string& path, Hasher* content) {
  const std::string text = ReadFile(path);
  content->Add(text);
  const Header header = ParseHeader(path, text);

  const PlyElement* vertex_element = nullptr;
  const PlyElement* face_element = nullptr;
  for (const auto& e : header.elements) {
    if (e.name == "vertex") vertex_element = &e;
    if (e.name == "face") face_element = &e;
  }
  if (vertex_element == nullptr || vertex_element->count == 0)
    throw InputError(path + ": no vertices (no 'element vertex' with a count above 0)");
  if (face_element == nullptr || face_element->count == 0)
    throw InputError(path +
                     ": no faces: a mesh needs triangles (point-cloud models are read "
                     "from .pcd files)");
  const int px = FindProperty(*vertex_element, {"x"});
  const int py = FindProperty(*vertex_element, {"y"});
  const int pz = FindProperty(*vertex_element, {"z"});
  if (px < 0 || py < 0 || pz < 0) throw InputError(path + ": vertex element without x, y, z");
  const int nx = FindProperty(*vertex_element, {"nx", "normal_x"});
  const int ny = FindProperty(*vertex_element, {"ny", "normal_y"});
  const int nz = FindProperty(*vertex_element, {"nz", "normal_z"});
  const int red = FindProperty(*vertex_element, {"red", "r", "diffuse_red"});
  const int green = FindProperty(*vertex_element, {"green", "g", "diffuse_green"});
  const int blue = FindProperty(*vertex_element, {"blue", "b", "diffuse_blue"});
  const bool has_normals = nx >= 0 && ny >= 0 && nz >= 0;
  const bool has_colors = red >= 0 && green >= 0 && blue >= 0;
  const int indices = FindProperty(*face_element, {"vertex_indices", "vertex_index"});
  if (indices < 0 || !face_element->properties[indices].is_list)
    throw InputError(path + ": face element without a vertex_indices list");

  ValueReader reader(header.format, std::string_view(text).substr(header.body_offset));
  // A corrupt count must not turn into a huge allocation: each element needs at least its
  // fixed-size values (binary) or two characters per value (ASCII) of the remaining body.
  for (const auto& e : header.elements) {
    size_t min_bytes = 0;
    for (const auto& p : e.properties)
      min_bytes += p.is_list ? SizeOf(p.count_type) : SizeOf(p.type);
    if (header.format == PlyFormat::kAscii) min_bytes = 2 * e.properties.size();
    if (min_bytes > 0 && e.count > reader.remaining_bytes() / min_bytes + 1) {
      throw InputError(
          fmt::format("{}: truncated: the header announces {} {} elements, more than "
                      "the {} bytes of data can hold",
                      path, e.count, e.name, reader.remaining_bytes()));
    }
  }

  Mesh mesh;
  mesh.positions.reserve(vertex_element->count);
  std::vector<bool> usable_normal;
  std::vector<int> polygon;
  for (const auto& element : header.elements) {
    for (uint64_t index = 0; index < element.count; ++index) {
      try {
        if (&element == vertex_element) {
          double values[3] = {0, 0, 0}, normal[3] = {0, 0, 0};
          Rgb8 color{0, 0, 0};
          for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
            const PlyProperty& property = element.properties[p];
            if (property.is_list) {
              const auto n = static_cast<uint64_t>(reader.Next(property.count_type));
              for (uint64_t k = 0; k < n; ++k) reader.Next(property.type);
              continue;
            }
            const double value = reader.Next(property.type);
            if (p == px) values[0] = value;
            if (p == py) values[1] = value;
            if (p == pz) values[2] = value;
            if (p == nx) normal[0] = value;
            if (p == ny) normal[1] = value;
            if (p == nz) normal[2] = value;
            if (p == red) color[0] = ToColorByte(value, property.type);
            if (p == green) color[1] = ToColorByte(value, property.type);
            if (p == blue) color[2] = ToColorByte(value, property.type);
          }
          const Eigen::Vector3d position(values[0], values[1], values[2]);
          // Beyond a float's range the cast to float would be undefined.
          if (!position.allFinite() ||
              position.cwiseAbs().maxCoeff() > std::numeric_limits<float>::max())
            throw InputError(fmt::format(
                "{}: vertex {} has a non-finite coordinate, or one beyond a float's range", path,
                index));
          mesh.positions.push_back(position.cast<float>());
          if (has_normals) {
            const Eigen::Vector3d n(normal[0], normal[1], normal[2]);
            if (!n.allFinite() || !std::isfinite(n.norm()))
              throw InputError(fmt::format("{}: vertex {} has a non-finite normal", path, index));
            usable_normal.push_back(n.norm() > 1e-12);
            mesh.normals.push_back(n.norm() > 1e-12 ? Eigen::Vector3f(n.normalized().cast<float>())
                                                    : Eigen::Vector3f::UnitZ());
          }
          if (has_colors) mesh.colors.push_back(color);
        } else if (&element == face_element) {
          polygon.clear();
          for (int p = 0; p < static_cast<int>(element.properties.size()); ++p) {
            const PlyProperty& property = element.properties[p];
            const uint64_t n =
                property.is_list ? static_cast<uint64_t>(reader.Next(property.count_type)) : 1;
            for (uint64_t k = 0; k < n; ++k) {
              const double value = reader.Next(property.type);
              if (p != indices) continue;
              if (!(value >= 0 && value < static_cast<double>(vertex_element->count)))
                throw InputError(
                    fmt::format("{}: face {} refers to vertex {}, but the file has "
                                "{} vertices",
                                path, index, value, vertex_element->count));
              polygon.push_back(static_cast<int>(value));
            }
          }
          if (polygon.size() < 3)
            throw InputError(fmt::format("{}: face {} has {} vertices, expected at least 3", path,
                                         index, polygon.size()));
          for (size_t k = 1; k + 1 < polygon.size(); ++k)
            mesh.triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
        } else {
          for (const auto& property : element.properties) {
            const uint64_t n =
                property.is_list ? static_cast<uint64_t>(reader.Next(property.count_type)) : 1;
            for (uint64_t k = 0; k < n; ++k) reader.Next(property.type);
          }
        }
      } catch (const EndOfData&) {
        throw InputError(fmt::format("{}: truncated: the data ends in {} {} of {}", path,
                                     element.name, index, element.count));
      } catch (const BadToken& bad) {
        throw InputError(fmt::format("{}: expected a number in {} {}, found '{}'", path,
                                     element.name, index, bad.token));
      }
    }
  }

  if (!has_normals ||
      std::find(usable_normal.begin(), usable_normal.end(), false) != usable_normal.end()) {
    const std::vector<Eigen::Vector3f> computed =
        AreaWeightedNormals(mesh.positions, mesh.triangles);
    if (!has_normals) {
      mesh.normals = computed;
    } else {
      for (size_t i = 0; i < mesh.normals.size(); ++i)
        if (!usable_normal[i]) mesh.normals[i] = computed[i];
    }
  }
  return mesh;
}

}  // namespace evalrun
