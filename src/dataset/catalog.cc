#include "dataset/catalog.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "config/document.h"
#include "config/fields.h"
#include "dataset/manifest.h"
#include "dataset/mesh_ops.h"
#include "dataset/model_files.h"
#include "dataset/primitives.h"
#include "dataset/texture.h"
#include "geometry/angles.h"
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
constexpr double kMinDiagonal = 0.002;  // metres
// BOP's models_info sizes are the model's exact extents; a resampled or re-exported model of
// the same object stays within a few per cent, a wrong id or unit does not.
constexpr double kBopSizeTolerance = 0.05;  // of the largest extent

std::string KnownIds(const std::vector<std::string>& ids) {
  return fmt::format("{}", fmt::join(ids, ", "));
}

// "12.5 km", "1414 m", "75.8 mm".
std::string FormatLength(double metres) {
  if (metres >= 1e4) return fmt::format("{:.4g} km", metres / 1000);
  return metres >= 1 ? fmt::format("{:.4g} m", metres) : fmt::format("{:.3g} mm", metres * 1000);
}

std::string FormatSize(const Eigen::Vector3d& metres) {
  const bool in_m = metres.maxCoeff() >= 1;
  const Eigen::Vector3d v = in_m ? metres : Eigen::Vector3d(metres * 1000);
  return fmt::format("{:.4g} x {:.4g} x {:.4g} {}", v.x(), v.y(), v.z(), in_m ? "m" : "mm");
}

// The unit a model is in when `scale` converts it to metres ("millimetres" for 0.001).
std::string UnitOfScale(double scale) {
  const std::pair<double, const char*> units[] = {{1e-6, "micrometres"}, {1e-3, "millimetres"},
                                                  {1e-2, "centimetres"}, {0.0254, "inches"},
                                                  {1, "metres"},         {1e3, "kilometres"}};
  for (const auto& [factor, name] : units)
    if (std::abs(scale / factor - 1) < 1e-9) return name;
  return fmt::format("units of {:g} m", scale);
}

// The largest distance between two points of a generated primitive (T: ObjectEntry or
// ObjectPart), in its own units: a lower bound of the bounding-box diagonal of anything that
// contains it, however it is turned, known before tessellating it.
template <typename T>
double PrimitiveDiameter(const T& s) {
  switch (s.shape) {
    case PrimitiveShape::kBox:
      return s.extent.norm();
    case PrimitiveShape::kRoundedBox:
      return (s.extent - Eigen::Vector3d::Constant(2 * s.edge_radius)).norm() + 2 * s.edge_radius;
    case PrimitiveShape::kCylinder:
      return std::hypot(2 * s.radius, s.height);
    case PrimitiveShape::kCone:
      return std::max(2 * s.radius, std::hypot(s.radius, s.height));
    case PrimitiveShape::kSphere:
      return 2 * s.radius;
    case PrimitiveShape::kTorus:
      return 2 * (s.major_radius + s.minor_radius);
    case PrimitiveShape::kNone:
      break;
  }
  return 0;
}

// The scale-sanity message: `diagonal` (metres) is outside [kMinDiagonal, kMaxDiagonal].
std::string ScaleMessage(const std::string& source, double diagonal, double scale, bool at_least) {
  const bool big = !(diagonal < kMaxDiagonal);  // NaN counts as big: no finite size
  const double suggested = big ? scale / 1000 : scale * 1000;
  return fmt::format(
      "{} spans {}{} (bounding-box diagonal after scale {:g}): is it in {}? set "
      "\"scale\": {:g} (the scale looks off by 1000; real objects span {} to {})",
      source, at_least ? "at least " : "", FormatLength(diagonal), scale, UnitOfScale(suggested),
      suggested, FormatLength(kMinDiagonal), FormatLength(kMaxDiagonal));
}

// An object's entry in a BOP models_info.json (bop_obj_id), found before the parallel load.
struct BopSource {
  std::string path;                       // the models_info.json
  const nlohmann::json* entry = nullptr;  // the object's entry (owned by the file cache)
};

// A models_info.json: a JSON object keyed by object id. `where` is "MANIFEST: KEY" of the key
// that named it, so a missing or malformed file says who asked for it.
nlohmann::json LoadBopModelsInfo(const std::string& path, const std::string& where) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  nlohmann::json root;
  try {
    root = ParseJson(text, path);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {} (expected a BOP models_info.json)", where, e.what()));
  }
  if (!root.is_object()) {
    throw InputError(
        fmt::format("{}: {}: expected a BOP models_info.json, an object keyed by "
                    "object id ({{\"1\": {{...}}, ...}}), found {}",
                    where, path, DescribeJson(root)));
  }
  return root;
}

// Resolves and loads (once per file, into `files`) the models_info.json of object `index` and
// finds its entry. Throws InputError naming the manifest key at fault.
BopSource FindBopEntry(const Document& document, const ManifestOptions& manifest, size_t index,
                       std::map<std::string, nlohmann::json>* files) {
  const ObjectEntry& entry = manifest.objects[index];
  const std::string key = fmt::format("objects[{}]", index);
  const bool own = !entry.bop_models_info.empty();
  const std::string file_key = own ? JoinKey(key, "bop_models_info") : "bop_models_info";
  const std::string origin = document.OriginOf(file_key);
  BopSource source;
  source.path =
      ResolvePath(ParentFolder(origin), own ? entry.bop_models_info : manifest.bop_models_info);
  auto file = files->find(source.path);
  if (file == files->end())
    file =
        files->emplace(source.path, LoadBopModelsInfo(source.path, origin + ": " + file_key)).first;
  const auto found = file->second.find(std::to_string(entry.bop_obj_id));
  if (found == file->second.end()) {
    std::vector<std::string> known;
    for (auto it = file->second.begin(); it != file->second.end(); ++it) known.push_back(it.key());
    // Numeric order (JSON object keys sort as text: 1, 10, 2).
    std::sort(known.begin(), known.end(), [](const std::string& a, const std::string& b) {
      return a.size() != b.size() ? a.size() < b.size() : a < b;
    });
    if (known.size() > 30) {
      known.resize(30);
      known.push_back("...");
    }
    const std::string id_key = JoinKey(key, "bop_obj_id");
    throw InputError(fmt::format("{}: {}: expected an object id of {} (known: {}), found {}",
                                 document.OriginOf(id_key), id_key, source.path, KnownIds(known),
                                 entry.bop_obj_id));
  }
  source.entry = &*found;
  return source;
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
    const Eigen::Vector3d r = part.rotation_deg * kRadPerDeg;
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
                       const BopSource* bop, TextureCache* textures) {
  const ObjectEntry& entry = manifest.objects[index];
  const std::string key = fmt::format("objects[{}]", index);
  const auto fail = [&](const std::string& field, const std::string& message) {
    const std::string path = JoinKey(key, field);
    throw InputError(document.OriginOf(path) + ": " + path + ": " + message);
  };

  ObjectModel model;
  model.id = entry.id;
  model.bop_obj_id = entry.bop_obj_id;
  Hasher content;
  content.Add(kMeshHashVersion);
  // A generated shape in millimetres without its scale would be tessellated for minutes into
  // gigabytes at 0.05 mm chord error: its size is checked before generating it.
  double least_diameter = 0;
  for (const ObjectPart& part : entry.parts)
    least_diameter = std::max(least_diameter, entry.scale * PrimitiveDiameter(part));
  if (entry.parts.empty()) least_diameter = entry.scale * PrimitiveDiameter(entry);
  if (least_diameter > kMaxDiagonal) {
    fail("scale", ScaleMessage(entry.parts.empty() ? "generated:" + ToString(entry.shape)
                                                   : "a part of the compound",
                               least_diameter, entry.scale, /*at_least=*/true));
  }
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

  // Broken inputs fail the load (as a broken mesh does): a model 1000 times off would render
  // as a speck or fill the view, and every number of the run would be wrong.
  const double diagonal = model.mesh.Bounds().diagonal().norm();
  if (!(diagonal <= kMaxDiagonal && diagonal >= kMinDiagonal))
    fail("scale", ScaleMessage(model.source, diagonal, entry.scale, /*at_least=*/false));

  BopModelInfo bop_info;
  if (bop) {
    const std::string id_key = JoinKey(key, "bop_obj_id");
    try {
      bop_info = ParseBopModelInfo(*bop->entry, std::to_string(entry.bop_obj_id), entry.scale);
    } catch (const OptionError& e) {  // the fault is in the models_info file: name it first
      throw InputError(fmt::format("{}: {}: {} (object \"{}\", {} of {})", bop->path, e.key(),
                                   e.what(), entry.id, id_key, document.OriginOf(id_key)));
    }
    const Eigen::Vector3d size = model.mesh.Bounds().sizes().cast<double>();
    if (bop_info.has_size && (size - bop_info.size).cwiseAbs().maxCoeff() >
                                 kBopSizeTolerance * bop_info.size.maxCoeff()) {
      const double ratio = bop_info.size.maxCoeff() / size.maxCoeff();
      const std::string hint =
          ratio > 500 && ratio < 2000
              ? "; it is 1000 times the model: the model file and models_info.json must share "
                "units (BOP: millimetres, with \"scale\": 0.001)"
          : ratio > 1.0 / 2000 && ratio < 1.0 / 500
              ? "; it is 1/1000 of the model: the model file and models_info.json must share "
                "units (BOP: millimetres, with \"scale\": 0.001)"
              : "; is bop_obj_id the right entry?";
      fail("bop_obj_id",
           fmt::format("{} gives object {} a size of {} after scale {:g}, but {} spans {}: "
                       "expected the entry of this model{}",
                       bop->path, entry.bop_obj_id, FormatSize(bop_info.size), entry.scale,
                       model.source, FormatSize(size), hint));
    }
  }

  content.Add(static_cast<uint64_t>(entry.recenter));
  Eigen::Vector3f shift = Eigen::Vector3f::Zero();
  if (entry.recenter) {
    shift = -model.mesh.Bounds().center();
    TranslateMesh(shift, &model.mesh);
  }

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

  if (bop) {
    // models_info describes the file's frame: follow the mesh when it was re-centred.
    model.symmetry = bop_info.symmetry;
    model.symmetry.origin += shift.cast<double>();
  } else {
    try {
      model.symmetry = ParseSymmetry(entry.symmetry, entry.scale);
    } catch (const OptionError& e) {  // Check() already accepted it; kept for a clear message
      fail(e.key(), e.what());
    }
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
  // models_info.json files are read first, once each, so the parallel loads only look up.
  std::map<std::string, nlohmann::json> bop_files;
  std::vector<BopSource> bop_sources(selected.size());
  for (size_t k = 0; k < selected.size(); ++k) {
    if (manifest.objects[selected[k]].bop_obj_id == 0) continue;
    try {
      bop_sources[k] = FindBopEntry(document, manifest, selected[k], &bop_files);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  ParallelFor(selected.size(), 0, [&](size_t k, int) {
    if (errors[k]) return;
    try {
      const Timer object_timer;
      const BopSource* bop = bop_sources[k].entry ? &bop_sources[k] : nullptr;
      catalog.objects[k] = LoadObject(document, manifest, selected[k], bop, &textures);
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
