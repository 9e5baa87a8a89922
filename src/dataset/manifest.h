#pragma once

// The typed form of a dataset manifest (datasets/*.json|yaml). Read with ReadOptions, so wrong
// types and unknown keys are one-line errors naming file and key path, and documented for
// `evalrun list options` by DocumentOptions<ManifestOptions>("dataset").

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "config/fields.h"
#include "geometry/symmetry.h"

namespace evalrun {

// Generated shapes, each centred at its bounding-box centre with z up (cylinder, cone and torus
// axes along z, the cone's apex at +z).
enum class PrimitiveShape { kNone, kBox, kRoundedBox, kCylinder, kCone, kSphere, kTorus };

std::string ToString(PrimitiveShape shape);

struct TessellationOptions {
  // 0.05 mm keeps a 5 cm sphere's triangles within half the 0.1 mm the renderer tests allow.
  double max_chord_error = 5e-5;

  template <class V>
  void VisitFields(V& v) {
    v("max_chord_error", max_chord_error,
      "largest distance between a generated curved surface and its triangles, metres");
  }
  void Check() const { CheckRange("max_chord_error", max_chord_error, 1e-6, 1e-2); }
};

// The shape and dimension fields of a generated primitive (ObjectPart and ObjectEntry).
template <class V, class T>
void VisitPrimitiveFields(V& v, T& s, const char* shape_doc) {
  v("shape", s.shape, shape_doc,
    {{"box", PrimitiveShape::kBox},
     {"rounded_box", PrimitiveShape::kRoundedBox},
     {"cylinder", PrimitiveShape::kCylinder},
     {"cone", PrimitiveShape::kCone},
     {"sphere", PrimitiveShape::kSphere},
     {"torus", PrimitiveShape::kTorus}});
  v("extent", s.extent, "box, rounded_box: size along x, y, z");
  v("radius", s.radius, "cylinder, cone (base), sphere: radius");
  v("height", s.height, "cylinder, cone: height along z");
  v("major_radius", s.major_radius, "torus: distance from its axis to the tube centre");
  v("minor_radius", s.minor_radius, "torus: tube radius");
  v("edge_radius", s.edge_radius, "rounded_box: radius of the rounded edges and corners");
}

// One generated part of a compound object: a primitive with its dimensions (as ObjectEntry's),
// its own colour, and where it sits in the object's frame: rotated by rotation_deg (about x,
// then y, then z, degrees) about its own centre, then moved to position.
struct ObjectPart {
  PrimitiveShape shape = PrimitiveShape::kNone;
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  double radius = 0;
  double height = 0;
  double major_radius = 0;
  double minor_radius = 0;
  double edge_radius = 0;
  std::vector<int> color;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();

  template <class V>
  void VisitFields(V& v) {
    VisitPrimitiveFields(v, *this, "the part's primitive");
    v("color", color, "[r, g, b] 0..255 (default: the object's color)");
    v("position", position, "the part's centre in the object's frame");
    v("rotation_deg", rotation_deg, "rotation about x, then y, then z, degrees");
  }
  void Check() const;
};

// One entry of `objects`. Either `shape` with its dimensions, `parts`, or `file`. Lengths
// (dimensions, symmetry origins) are in the model's units; `scale` converts them, and the file, to
// metres.
struct ObjectEntry {
  std::string id;
  std::string file;
  PrimitiveShape shape = PrimitiveShape::kNone;
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  double radius = 0;
  double height = 0;
  double major_radius = 0;
  double minor_radius = 0;
  double edge_radius = 0;
  double scale = 1;
  std::vector<int> color;
  nlohmann::json symmetry = "none";
  bool recenter = false;
  double splat_radius = 0;
  std::vector<ObjectPart> parts;
  int bop_obj_id = 0;
  std::string bop_models_info;

  template <class V>
  void VisitFields(V& v) {
    v("id", id, "object id: letters, digits, '_', '-', '.'; unique in the manifest");
    v("file", file, "model file (.obj, .ply, .pcd), relative to the manifest");
    VisitPrimitiveFields(v, *this, "generated primitive instead of a file");
    v("scale", scale, "factor from the model's units to metres (0.001 for millimetres)");
    v("color", color,
      "[r, g, b] 0..255: colour of a primitive or of a mesh without texture or vertex colours");
    v("symmetry", symmetry,
      "none, sphere, cube, {continuous: axis, discrete: [...], origin: point}, "
      "{discrete: [[9 values]...]}, {half_turns_about: [axes]}, or BOP's "
      "{symmetries_continuous, symmetries_discrete}");
    v("recenter", recenter, "move the model so its bounding-box centre is the origin");
    v("splat_radius", splat_radius, "point clouds: splat radius, metres (0: from point spacing)");
    v("parts", parts,
      "a compound of generated primitives, each with its own colour and placement (a can "
      "with a label band, a button on a base, a stool)");
    v("bop_obj_id", bop_obj_id,
      "BOP object id: the symmetry comes from this entry of the models_info.json (0: none; "
      "then `symmetry` applies)");
    v("bop_models_info", bop_models_info,
      "this object's BOP models_info.json, relative to the manifest (default: the manifest's)");
  }
  void Check() const;
};

struct ManifestOptions {
  std::string name;
  std::string description;
  TessellationOptions tessellation;
  std::string bop_models_info;
  std::vector<ObjectEntry> objects;

  template <class V>
  void VisitFields(V& v) {
    v("name", name, "dataset name, as reports show it");
    v("description", description, "what the dataset is and where it comes from");
    v("tessellation", tessellation, "how finely generated primitives are triangulated");
    v("bop_models_info", bop_models_info,
      "BOP models_info.json, relative to the manifest: objects with a bop_obj_id take their "
      "symmetries from it (in the model file's units, times the object's scale)");
    v("objects", objects, "the objects, in the order reports list them");
  }
  void Check() const;  // a name, at least one object, unique ids, a models_info for bop_obj_id
};

// The manifest's `symmetry` value of an object. `scale` converts origins and BOP offsets to
// metres. Throws OptionError with a key relative to the object ("symmetry.discrete[1]").
// A continuous symmetry may carry extra discrete rotations (BOP lists symmetries_discrete
// beside symmetries_continuous): a cylinder is {continuous: [0,0,1], discrete: [half turn
// about x]}, and its symmetry set is every turn about the axis times each listed rotation.
Symmetry ParseSymmetry(const nlohmann::json& value, double scale);

// What evalrun reads of one object's entry in a BOP models_info.json
// ({"1": {"diameter": 102.1, "min_x": ..., "size_x": 75.8, ..., "symmetries_continuous": [...],
// "symmetries_discrete": [...]}, ...}): its symmetry (kNone when it lists none) and its
// bounding-box size. Lengths there are in the model file's units (BOP: millimetres, as its PLY
// files) and are multiplied by `scale`, like the mesh, so symmetry origin and mesh agree.
struct BopModelInfo {
  Symmetry symmetry;
  bool has_size = false;                           // size_x, size_y and size_z were all given
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // metres (times scale)
};

// Parses `entry`, found under `key` (the object id, "5") of a models_info.json root. Throws
// OptionError keyed from the file's root ("5.symmetries_discrete[0]"): a transform that is not
// rigid (rotation part not orthonormal with determinant +1, last row not 0 0 0 1),
// translations that are not turns about one point, a malformed axis or size.
BopModelInfo ParseBopModelInfo(const nlohmann::json& entry, const std::string& key, double scale);

}  // namespace evalrun
