#include "dataset/catalog.h"

#include <algorithm>
#include <exception>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <Eigen/Geometry>

#include "config/document.h"
#include "config/fields.h"
#include "dataset/manifest.h"
#include "dataset/mesh_ops.h"
#include "dataset/model_files.h"
#include "dataset/primitives.h"
#include "dataset/texture.h"
#include "util/error.h"
#include "util/files.h"
#include "util/hash.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// Part of every content hash: bump it when a loader or generator changes the meshes it makes
// from the same inputs, so training caches keyed on the hash are rebuilt.
constexpr uint64_t kMeshHashVersion = 1;

// Real objects lie between a grain of rice and a room; outside that, the units are wrong.
constexpr double kMaxDiagonal = 20.0;   // metres
constexpr double kMinDiagonal = 0.001;  // metres

std::string KnownIds(const std::vector<std::string>& ids) {
  return fmt::format("{}", fmt::join(ids, ", "));
}

// The primitive `entry` (an ObjectEntry or ObjectPart) describes, `s` times its size.
template <typename T>
Mesh Generate(const T& entry, double s, const TessellationOptions& tessellation, Hasher* content) {
  const double error = tessellation.max_chord_error;
  content->Add("generated").Add(ToString(entry.shape)).Add(s).Add(error);
  for (double v : {entry.extent.x(), entry.extent.y(), entry.extent.z(), entry.radius, entry.height,
                   entry.major_radius, entry.minor_radius, entry.edge_radius})
    content->Add(v);
  switch (entry.shape) {
    case PrimitiveShape::kBox:
      return MakeBox(s * entry.extent);
    case PrimitiveShape::kRoundedBox:
      return MakeRoundedBox(s * entry.extent, s * entry.edge_radius, error);
    case PrimitiveShape::kCylinder:
      return MakeCylinder(s * entry.radius, s * entry.height, error);
    case PrimitiveShape::kCone:
      return MakeCone(s * entry.radius, s * entry.height, error);
    case PrimitiveShape::kSphere:
      return MakeSphere(s * entry.radius, error);
    case PrimitiveShape::kTorus:
      return MakeTorus(s * entry.major_radius, s * entry.minor_radius, error);
    case PrimitiveShape::kNone:
      break;
  }
  EVALRUN_CHECK(false, "no shape to generate");
  return {};
}

// A compound object: every part generated, coloured (vertex colours: the part's colour, else the
// object's, else the default), placed, and joined into one mesh.
Mesh GenerateCompound(const ObjectEntry& entry, const TessellationOptions& tessellation,
                      Hasher* content) {
  Mesh mesh;
  const double s = entry.scale;
  content->Add("compound").Add(static_cast<uint64_t>(entry.parts.size()));
  for (const ObjectPart& part : entry.parts) {
    Mesh piece = Generate(part, s, tessellation, content);
    const Eigen::Vector3d r = part.rotation_deg * (M_PI / 180.0);
    const Eigen::Matrix3f rotation = (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix()
                                         .cast<float>();
    const Eigen::Vector3f offset = (s * part.position).cast<float>();
    const std::vector<int>& color = !part.color.empty() ? part.color : entry.color;
    Rgb8 rgb = mesh.base_color;
    if (color.size() == 3) rgb = Rgb8{uint8_t(color[0]), uint8_t(color[1]), uint8_t(color[2])};
    for (int i = 0; i < 3; ++i) content->Add(part.position[i]).Add(part.rotation_deg[i]);
    for (int c = 0; c < 3; ++c) content->Add(static_cast<uint64_t>(rgb[c]));
    const int base = static_cast<int>(mesh.positions.size());
    for (size_t v = 0; v < piece.positions.size(); ++v) {
      mesh.positions.push_back(rotation * piece.positions[v] + offset);
      mesh.normals.push_back(rotation * piece.normals[v]);
      mesh.colors.push_back(rgb);
    }
    for (const Eigen::Vector3i& t : piece.triangles)
      mesh.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  }
  return mesh;
}

ObjectModel LoadObject(const Document& document, const ManifestOptions& manifest, size_t index,
                       TextureCache* textures) {
  const ObjectEntry& entry = manifest.objects[index];
  const std::string key = fmt::format("objects[{}]", index);
  const auto fail = [&](const std::string& field, const std::string& message) {
    const std::string path = JoinKey(key, field);
    throw InputError(document.OriginOf(path) + ": " + path + ": " + message);
  };

  ObjectModel model;
  model.id = entry.id;
  Hasher content;
  content.Add(kMeshHashVersion);
  if (!entry.parts.empty()) {
    model.source = fmt::format("generated:compound({} parts)", entry.parts.size());
    model.mesh = GenerateCompound(entry, manifest.tessellation, &content);
  } else if (entry.shape != PrimitiveShape::kNone) {
    model.source = "generated:" + ToString(entry.shape);
    model.mesh = Generate(entry, entry.scale, manifest.tessellation, &content);
  } else {
    // Relative to the file that named it (a manifest may extend another one elsewhere).
    const std::string folder = ParentFolder(document.OriginOf(JoinKey(key, "file")));
    model.source = ResolvePath(folder, entry.file);
    content.Add("file");
    model.mesh = LoadModelFile(model.source, textures, &content);
    content.Add(entry.scale);
    ScaleMesh(static_cast<float>(entry.scale), &model.mesh);
  }

  const double diagonal = model.mesh.Bounds().diagonal().norm();
  if (!(diagonal <= kMaxDiagonal && diagonal >= kMinDiagonal)) {
    fail("scale",
         fmt::format("{} has a bounding-box diagonal of {:.4g} m after scale {}: the scale looks "
                     "off by 1000 (millimetres read as metres, or the reverse); set scale to {} "
                     "if the model is in {}",
                     model.source, diagonal, entry.scale,
                     diagonal > kMaxDiagonal ? entry.scale / 1000 : entry.scale * 1000,
                     diagonal > kMaxDiagonal ? "millimetres" : "kilometres"));
  }

  content.Add(static_cast<uint64_t>(entry.recenter));
  if (entry.recenter) TranslateMesh(-model.mesh.Bounds().center(), &model.mesh);

  if (!entry.color.empty() && entry.parts.empty()) {
    if (model.mesh.texture || !model.mesh.colors.empty()) {
      fail("color", fmt::format("expected no color for {}: it has its own {}", model.source,
                                model.mesh.texture ? "texture" : "vertex colours"));
    }
    for (int c = 0; c < 3; ++c) model.mesh.base_color[c] = static_cast<uint8_t>(entry.color[c]);
  }
  for (int c = 0; c < 3; ++c) content.Add(static_cast<uint64_t>(model.mesh.base_color[c]));

  if (entry.splat_radius > 0) {
    if (!model.mesh.is_point_cloud)
      fail("splat_radius", "expected no splat_radius for " + model.source + ": it is a mesh");
    model.mesh.splat_radius = static_cast<float>(entry.splat_radius);
  }
  if (model.mesh.is_point_cloud) content.Add(static_cast<double>(model.mesh.splat_radius));

  try {
    model.symmetry = ParseSymmetry(entry.symmetry, entry.scale);
  } catch (const OptionError& e) {  // Check() already accepted it; kept for a clear message
    fail(e.key(), e.what());
  }
  CheckMeshInvariants(model.mesh, model.source);
  model.content_hash = content.Digest();
  return model;
}

}  // namespace

const ObjectModel& Catalog::Find(const std::string& id) const {
  std::vector<std::string> ids;
  for (const auto& object : objects) {
    if (object.id == id) return object;
    ids.push_back(object.id);
  }
  throw InputError(
      fmt::format("{}: no object \"{}\" (known: {})", manifest_path, id, KnownIds(ids)));
}

Catalog LoadCatalog(const std::string& manifest_path) { return LoadCatalog(manifest_path, {}); }

Catalog LoadCatalog(const std::string& manifest_path, const std::vector<std::string>& ids) {
  const Timer timer;
  const Document document = LoadDocument(manifest_path);
  ManifestOptions manifest;
  ReadOptions(document, document.root, "", &manifest);

  std::vector<std::string> all_ids;
  for (const auto& entry : manifest.objects) all_ids.push_back(entry.id);
  const std::set<std::string> wanted(ids.begin(), ids.end());
  for (const auto& id : wanted) {
    if (std::find(all_ids.begin(), all_ids.end(), id) == all_ids.end())
      throw InputError(
          fmt::format("{}: no object \"{}\" (known: {})", manifest_path, id, KnownIds(all_ids)));
  }

  std::vector<size_t> selected;
  for (size_t i = 0; i < manifest.objects.size(); ++i)
    if (wanted.empty() || wanted.count(manifest.objects[i].id)) selected.push_back(i);

  Catalog catalog;
  catalog.name = manifest.name;
  catalog.manifest_path = manifest_path;
  catalog.objects.resize(selected.size());
  // Objects load in parallel: decoding the textures dominates, one core per texture file.
  // Errors are collected per object so the one reported is the first in manifest order.
  TextureCache textures;  // one decode per texture file and load, shared by its objects
  std::vector<std::exception_ptr> errors(selected.size());
  ParallelFor(selected.size(), 0, [&](size_t k, int) {
    try {
      const Timer object_timer;
      catalog.objects[k] = LoadObject(document, manifest, selected[k], &textures);
      const ObjectModel& model = catalog.objects[k];
      Log(LogLevel::kDebug, "{}: {} ({} vertices, {} triangles{}) in {:.0f} ms", manifest_path,
          model.id, model.mesh.vertex_count(), model.mesh.triangle_count(),
          model.mesh.texture ? ", textured" : "", object_timer.ElapsedMs());
    } catch (...) {
      errors[k] = std::current_exception();
    }
  });
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
  Log(LogLevel::kDebug, "{}: {} objects, {} textures in {:.0f} ms", manifest_path,
      catalog.objects.size(), textures.size(), timer.ElapsedMs());
  return catalog;
}

}  // namespace evalrun
