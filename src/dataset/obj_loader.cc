#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "dataset/mesh_ops.h"
#include "dataset/model_files.h"
#include "dataset/text_scan.h"
#include "util/error.h"
#include "util/files.h"
#include "util/log.h"

namespace evalrun {
namespace {

[[noreturn]] void FailAt(const std::string& file, int line, const std::string& message) {
  throw InputError(fmt::format("{}: line {}: {}", file, line, message));
}

std::string StripComment(std::string_view line) {
  const size_t hash = line.find('#');
  return std::string(Trim(hash == std::string_view::npos ? line : line.substr(0, hash)));
}

struct Material {
  std::string name;
  bool has_kd = false;
  Eigen::Vector3f kd = Eigen::Vector3f::Constant(0.8f);
  std::string texture_path;       // resolved; empty when the material has no map_Kd
  std::string texture_reference;  // "file.mtl: line 12: map_Kd" for errors
};

// The file name of a map_Kd line, after its options (-s 1 1 1, -bm 0.5, ...). Names may
// contain blanks, so it is the rest of the line from the first non-option token.
std::string TextureFileName(std::string_view arguments) {
  static const std::map<std::string_view, int> kOptionArguments = {
      {"-blendu", 1},  {"-blendv", 1}, {"-boost", 1}, {"-cc", 1}, {"-clamp", 1},
      {"-imfchan", 1}, {"-texres", 1}, {"-type", 1},  {"-bm", 1}, {"-mm", 2},
      {"-o", 3},       {"-s", 3},      {"-t", 3}};
  std::vector<std::string_view> tokens;
  SplitBlanks(arguments, &tokens);
  size_t i = 0;
  while (i < tokens.size()) {
    const auto option = kOptionArguments.find(tokens[i]);
    if (option == kOptionArguments.end()) break;
    ++i;
    // -o/-s/-t take one to three numbers; the others a fixed count.
    const bool variable = option->second == 3;
    for (int k = 0; k < option->second && i < tokens.size(); ++k) {
      double unused;
      if (variable && k > 0 && !ParseNumber(tokens[i], &unused)) break;
      ++i;
    }
  }
  if (i >= tokens.size()) return "";
  std::string name(Trim(arguments.substr(tokens[i].data() - arguments.data())));
  std::replace(name.begin(), name.end(), '\\', '/');  // files written on Windows
  return name;
}

void ParseMtl(const std::string& path, const std::string& text, std::vector<Material>* materials) {
  LineScanner scanner(text);
  std::string_view raw;
  std::vector<std::string_view> tokens;
  Material* current = nullptr;
  while (scanner.Next(&raw)) {
    const std::string line = StripComment(raw);
    SplitBlanks(line, &tokens);
    if (tokens.empty()) continue;
    const std::string_view keyword = tokens[0];
    const std::string_view rest = Trim(std::string_view(line).substr(keyword.size()));
    if (keyword == "newmtl") {
      materials->emplace_back();
      materials->back().name = std::string(rest);
      current = &materials->back();
    } else if (keyword == "Kd" || keyword == "map_Kd") {
      if (current == nullptr)
        FailAt(path, scanner.line_number(), std::string(keyword) + " before any newmtl");
      if (keyword == "Kd") {
        float rgb[3];
        if (tokens.size() < 2 || !ParseNumber(tokens[1], &rgb[0])) continue;  // spectral/xyz Kd
        for (int c = 0; c < 3; ++c) {
          // "Kd r" alone means grey.
          const size_t t = std::min<size_t>(1 + c, tokens.size() - 1);
          if (!ParseNumber(tokens[t], &rgb[c]) || !std::isfinite(rgb[c]))
            FailAt(path, scanner.line_number(), "expected Kd r g b in 0..1, found '" + line + "'");
        }
        current->has_kd = true;
        current->kd = Eigen::Vector3f(rgb[0], rgb[1], rgb[2]);
      } else {
        const std::string name = TextureFileName(rest);
        if (name.empty()) FailAt(path, scanner.line_number(), "map_Kd without a file name");
        current->texture_path = ResolvePath(ParentFolder(path), name);
        current->texture_reference =
            fmt::format("{}: line {}: map_Kd {}", path, scanner.line_number(), name);
      }
    }
  }
}

struct Corner {
  long long v, vt, vn;  // 0-based; -1 when absent
};

struct Face {
  size_t first_corner;
  int corner_count;
  int material_name;  // index into the usemtl names, -1 before any usemtl
  int line;
};

struct VertexKey {
  long long v, vt, vn;
  int color_slot;
  bool operator==(const VertexKey& o) const {
    return v == o.v && vt == o.vt && vn == o.vn && color_slot == o.color_slot;
  }
};

struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.v) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<uint64_t>(k.vt + 1) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    h ^= static_cast<uint64_t>(k.vn + 1) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
    h ^= static_cast<uint64_t>(k.color_slot + 1) + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};

Rgb8 ToRgb8(const Eigen::Vector3f& unit_rgb) {
  Rgb8 out;
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<uint8_t>(std::lround(std::clamp(unit_rgb[c], 0.0f, 1.0f) * 255));
  return out;
}

class ObjReader {
 public:
  ObjReader(const std::string& path, TextureCache* textures, Hasher* content)
      : path_(path), textures_(textures), content_(content) {}

  Mesh Read() {
    const std::string text = ReadFile(path_);
    content_->Add(text);
    Parse(text);
    if (faces_.empty())
      throw InputError(path_ +
                       ": no faces ('f' lines): a mesh needs triangles (point-cloud "
                       "models are read from .pcd files)");
    CheckIndices();
    return Build();
  }

 private:
  void Parse(const std::string& text) {
    LineScanner scanner(text);
    std::string_view raw;
    std::vector<std::string_view> tokens;
    int current_material = -1;
    std::map<std::string, int> material_name_index;
    while (scanner.Next(&raw)) {
      const int line_number = scanner.line_number();
      const std::string line = StripComment(raw);
      SplitBlanks(line, &tokens);
      if (tokens.empty()) continue;
      const std::string_view keyword = tokens[0];
      if (keyword == "v") {
        ParseVertex(tokens, line_number);
      } else if (keyword == "vt") {
        if (tokens.size() < 2 || tokens.size() > 4)
          FailAt(path_, line_number, "expected 'vt u [v [w]]', found '" + line + "'");
        float uv[2] = {0, 0};
        for (size_t i = 1; i < std::min<size_t>(tokens.size(), 3); ++i)
          ReadCoordinate(tokens[i], "texture coordinate", uvs_.size() + 1, line_number, &uv[i - 1]);
        uvs_.emplace_back(uv[0], uv[1]);
      } else if (keyword == "vn") {
        if (tokens.size() != 4)
          FailAt(path_, line_number, "expected 'vn x y z', found '" + line + "'");
        float n[3];
        for (int i = 0; i < 3; ++i)
          ReadCoordinate(tokens[1 + i], "normal", normals_.size() + 1, line_number, &n[i]);
        normals_.emplace_back(n[0], n[1], n[2]);
      } else if (keyword == "f") {
        ParseFace(tokens, line_number, current_material);
      } else if (keyword == "mtllib") {
        ReadMaterialLibraries(Trim(std::string_view(line).substr(keyword.size())), line_number);
      } else if (keyword == "usemtl") {
        const std::string name(Trim(std::string_view(line).substr(keyword.size())));
        const auto [it, inserted] =
            material_name_index.emplace(name, static_cast<int>(material_names_.size()));
        if (inserted) material_names_.push_back(name);
        current_material = it->second;
      }
      // o, g, s, l, p and the free-form geometry keywords do not shape a triangle mesh.
    }
  }

  void ReadCoordinate(std::string_view token, const char* what, size_t index, int line,
                      float* out) const {
    if (!ParseNumber(token, out))
      FailAt(path_, line, fmt::format("expected a number, found '{}'", token));
    if (!std::isfinite(*out))
      FailAt(path_, line, fmt::format("{} {} has a non-finite value ({})", what, index, token));
  }

  void ParseVertex(const std::vector<std::string_view>& tokens, int line) {
    // x y z [w], or x y z r g b [a] (the vertex-colour extension of scanners and MeshLab).
    const size_t values = tokens.size() - 1;
    if (values != 3 && values != 4 && values != 6 && values != 7)
      FailAt(path_, line,
             fmt::format("expected 'v x y z' (optionally w, or r g b), found {} "
                         "values",
                         values));
    float p[3];
    for (int i = 0; i < 3; ++i)
      ReadCoordinate(tokens[1 + i], "vertex", positions_.size() + 1, line, &p[i]);
    positions_.emplace_back(p[0], p[1], p[2]);
    if (values >= 6) {
      float c[3];
      for (int i = 0; i < 3; ++i)
        ReadCoordinate(tokens[4 + i], "vertex colour", positions_.size(), line, &c[i]);
      vertex_colors_.push_back(ToRgb8(Eigen::Vector3f(c[0], c[1], c[2])));
    }
  }

  // OBJ indices count from 1; negative ones count back from the latest element.
  long long ResolveIndex(std::string_view token, size_t defined, const char* what, int line) const {
    long long index;
    if (!ParseNumber(token, &index))
      FailAt(path_, line, fmt::format("expected a {} index, found '{}'", what, token));
    if (index == 0) FailAt(path_, line, fmt::format("{} index 0 (OBJ indices start at 1)", what));
    if (index > 0) return index - 1;  // checked once the whole file is read
    const long long resolved = static_cast<long long>(defined) + index;
    if (resolved < 0)
      FailAt(path_, line,
             fmt::format("relative {} index {} reaches before the first {}", what, index, what));
    return resolved;
  }

  void ParseFace(const std::vector<std::string_view>& tokens, int line, int material) {
    if (tokens.size() < 4)
      FailAt(path_, line,
             fmt::format("expected a face with at least 3 vertices, found {}", tokens.size() - 1));
    Face face{corners_.size(), static_cast<int>(tokens.size()) - 1, material, line};
    for (size_t i = 1; i < tokens.size(); ++i) {
      const std::string_view token = tokens[i];
      const size_t slash1 = token.find('/');
      const size_t slash2 = slash1 == std::string_view::npos ? slash1 : token.find('/', slash1 + 1);
      Corner corner{-1, -1, -1};
      corner.v = ResolveIndex(token.substr(0, slash1), positions_.size(), "vertex", line);
      if (slash1 != std::string_view::npos) {
        const std::string_view vt =
            token.substr(slash1 + 1, slash2 == std::string_view::npos ? std::string_view::npos
                                                                      : slash2 - slash1 - 1);
        if (!vt.empty()) corner.vt = ResolveIndex(vt, uvs_.size(), "texture coordinate", line);
        if (slash2 != std::string_view::npos)
          corner.vn = ResolveIndex(token.substr(slash2 + 1), normals_.size(), "normal", line);
      }
      corners_.push_back(corner);
    }
    faces_.push_back(face);
  }

  void ReadMaterialLibraries(std::string_view names, int line) {
    // One name that may contain blanks, or several blank-separated names.
    std::vector<std::string> files;
    const std::string whole = ResolvePath(ParentFolder(path_), std::string(names));
    if (FileExists(whole)) {
      files.push_back(whole);
    } else {
      std::vector<std::string_view> tokens;
      SplitBlanks(names, &tokens);
      for (const auto& token : tokens)
        files.push_back(ResolvePath(ParentFolder(path_), std::string(token)));
    }
    if (files.empty()) FailAt(path_, line, "mtllib without a file name");
    for (const auto& file : files) {
      std::string text;
      try {
        text = ReadFile(file);
      } catch (const InputError& e) {
        FailAt(path_, line, std::string("mtllib: ") + e.what());
      }
      content_->Add(text);
      ParseMtl(file, text, &materials_);
    }
    has_material_library_ = true;
  }

  void CheckIndices() const {
    for (const Face& face : faces_) {
      for (int k = 0; k < face.corner_count; ++k) {
        const Corner& c = corners_[face.first_corner + k];
        const auto check = [&](long long index, size_t defined, const char* what) {
          if (index >= static_cast<long long>(defined))
            FailAt(path_, face.line,
                   fmt::format("face refers to {} {}, but the file defines {}", what, index + 1,
                               defined));
        };
        check(c.v, positions_.size(), "vertex");
        check(c.vt, uvs_.size(), "texture coordinate");
        check(c.vn, normals_.size(), "normal");
      }
    }
  }

  // The material of each usemtl name (nullptr: unknown or none); warns once per unknown name
  // when the file has material libraries (the YCB geometry-only meshes name materials
  // without any library, which just means "no material").
  std::vector<const Material*> ResolveMaterials() const {
    std::vector<const Material*> resolved;
    for (const auto& name : material_names_) {
      const Material* found = nullptr;
      for (const auto& m : materials_)
        if (m.name == name) found = &m;
      if (found == nullptr && has_material_library_)
        Log(LogLevel::kWarning, "{}: usemtl {} names no material of its mtllib files", path_, name);
      resolved.push_back(found);
    }
    return resolved;
  }

  Mesh Build() {
    const std::vector<const Material*> by_name = ResolveMaterials();
    const auto material_of = [&](const Face& f) {
      return f.material_name < 0 ? nullptr : by_name[f.material_name];
    };

    // One texture at most, and then every face must be textured.
    std::set<std::string> texture_paths;
    for (const Face& f : faces_)
      if (const Material* m = material_of(f); m != nullptr && !m->texture_path.empty())
        texture_paths.insert(m->texture_path);
    if (texture_paths.size() > 1)
      throw InputError(fmt::format("{}: uses {} textures ({}); a mesh carries one", path_,
                                   texture_paths.size(), fmt::join(texture_paths, ", ")));
    const bool textured = !texture_paths.empty();
    const Material* texture_material = nullptr;
    if (textured) {
      for (const Face& f : faces_) {
        const Material* m = material_of(f);
        if (m == nullptr || m->texture_path.empty())
          FailAt(path_, f.line, "face without a texture in a textured mesh (one texture per mesh)");
        for (int k = 0; k < f.corner_count; ++k)
          if (corners_[f.first_corner + k].vt < 0)
            FailAt(path_, f.line, "face without texture coordinates, but its material has map_Kd");
        texture_material = m;
      }
    }

    // Untextured: one colour for all faces is the base colour; several become vertex colours.
    const bool file_vertex_colors =
        !textured && !vertex_colors_.empty() && vertex_colors_.size() == positions_.size();
    if (!vertex_colors_.empty() && !file_vertex_colors && !textured)
      Log(LogLevel::kWarning, "{}: only some 'v' lines carry colours; ignoring them", path_);
    const Rgb8 default_color = Mesh().base_color;
    std::vector<Rgb8> slot_colors;  // per usemtl name, then the no-material slot
    for (const Material* m : by_name)
      slot_colors.push_back(m != nullptr && m->has_kd ? ToRgb8(m->kd) : default_color);
    slot_colors.push_back(default_color);
    const auto slot_of = [&](const Face& f) {
      return f.material_name < 0 ? static_cast<int>(by_name.size()) : f.material_name;
    };
    std::set<Rgb8> face_colors;
    for (const Face& f : faces_) face_colors.insert(slot_colors[slot_of(f)]);
    const bool material_vertex_colors = !textured && !file_vertex_colors && face_colors.size() > 1;

    Mesh mesh;
    if (textured) {
      mesh.base_color = {255, 255, 255};
    } else if (!file_vertex_colors && !material_vertex_colors) {
      mesh.base_color = *face_colors.begin();
    }

    std::unordered_map<VertexKey, int, VertexKeyHash> vertex_of;
    vertex_of.reserve(positions_.size() * 2);
    std::vector<long long> position_index;  // per output vertex
    std::vector<bool> has_normal;
    std::vector<Eigen::Vector3i> position_triangles;
    std::vector<int> corner_vertex;
    for (const Face& f : faces_) {
      corner_vertex.clear();
      for (int k = 0; k < f.corner_count; ++k) {
        const Corner& c = corners_[f.first_corner + k];
        const VertexKey key{c.v, textured ? c.vt : -1, c.vn,
                            material_vertex_colors ? slot_of(f) : -1};
        const auto [it, inserted] = vertex_of.emplace(key, static_cast<int>(mesh.positions.size()));
        if (inserted) {
          mesh.positions.push_back(positions_[c.v]);
          position_index.push_back(c.v);
          const bool usable_normal = c.vn >= 0 && normals_[c.vn].norm() > 1e-12f;
          has_normal.push_back(usable_normal);
          mesh.normals.push_back(usable_normal ? Eigen::Vector3f(normals_[c.vn].normalized())
                                               : Eigen::Vector3f::UnitZ());
          if (textured) mesh.uvs.push_back(uvs_[c.vt]);
          if (file_vertex_colors) mesh.colors.push_back(vertex_colors_[c.v]);
          if (material_vertex_colors) mesh.colors.push_back(slot_colors[slot_of(f)]);
        }
        corner_vertex.push_back(it->second);
      }
      for (int k = 1; k + 1 < f.corner_count; ++k) {
        mesh.triangles.emplace_back(corner_vertex[0], corner_vertex[k], corner_vertex[k + 1]);
        position_triangles.emplace_back(corners_[f.first_corner].v, corners_[f.first_corner + k].v,
                                        corners_[f.first_corner + k + 1].v);
      }
    }

    // Normals per position, not per output vertex: a texture seam splits a vertex, and both
    // halves must get the normal of all faces around the position.
    if (std::find(has_normal.begin(), has_normal.end(), false) != has_normal.end()) {
      const std::vector<Eigen::Vector3f> computed =
          AreaWeightedNormals(positions_, position_triangles);
      for (size_t i = 0; i < mesh.normals.size(); ++i)
        if (!has_normal[i]) mesh.normals[i] = computed[position_index[i]];
    }

    if (textured) {
      const TextureCache::Entry& entry =
          textures_->Get(texture_material->texture_path, texture_material->texture_reference);
      content_->Add(entry.file_hash);
      mesh.texture = entry.texture;
    }
    return mesh;
  }

  std::string path_;
  TextureCache* textures_;
  Hasher* content_;
  std::vector<Eigen::Vector3f> positions_;
  std::vector<Rgb8> vertex_colors_;
  std::vector<Eigen::Vector2f> uvs_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<Corner> corners_;
  std::vector<Face> faces_;
  std::vector<std::string> material_names_;
  std::vector<Material> materials_;
  bool has_material_library_ = false;
};

}  // namespace

Mesh LoadObj(const std::string& path, TextureCache* textures, Hasher* content) {
  return ObjReader(path, textures, content).Read();
}

}  // namespace evalrun
