#include "dataset/manifest.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace evalrun {
namespace {

using nlohmann::json;

// BOP writes rotations with 6-8 significant digits; anything further off is not a rotation.
constexpr double kRotationTolerance = 1e-3;
// Symmetry has no translations: BOP's must come from turning about one common point, to 1 mm.
constexpr double kOriginTolerance = 1e-3;

[[noreturn]] void Expected(const std::string& key, const std::string& expected, const json& found) {
  throw OptionError(key, expected + ", found " + DescribeJson(found));
}

std::vector<double> ReadNumbers(const json& node, size_t count, const std::string& key,
                                const std::string& expected) {
  if (!node.is_array() || node.size() != count) Expected(key, expected, node);
  std::vector<double> values;
  for (size_t i = 0; i < count; ++i) {
    if (!node[i].is_number() || !std::isfinite(node[i].get<double>()))
      Expected(key + "[" + std::to_string(i) + "]", "expected a number", node[i]);
    values.push_back(node[i].get<double>());
  }
  return values;
}

Eigen::Vector3d ReadVector3(const json& node, const std::string& key) {
  const std::vector<double> v = ReadNumbers(node, 3, key, "expected [x, y, z]");
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d ReadAxis(const json& node, const std::string& key) {
  const Eigen::Vector3d axis = ReadVector3(node, key);
  if (!(axis.norm() > 1e-9)) Expected(key, "expected a non-zero axis", node);
  return axis.normalized();
}

// The nearest exact rotation to `m` (printed values are rounded), after checking `m` is one.
Eigen::Matrix3d ToRotation(const Eigen::Matrix3d& m, const std::string& key) {
  const double orthogonality = (m.transpose() * m - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > kRotationTolerance || m.determinant() < 0) {
    throw OptionError(key, fmt::format("expected a rotation matrix (orthonormal, determinant +1), "
                                       "found one with |RtR - I| = {:.3g}, determinant {:.3g}",
                                       orthogonality, m.determinant()));
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Eigen::Matrix3d ReadRotation9(const json& node, const std::string& key) {
  const std::vector<double> v =
      ReadNumbers(node, 9, key, "expected a rotation as 9 row-major values");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = v[3 * r + c];
  return ToRotation(m, key);
}

void AddIfNew(const Eigen::Matrix3d& r, std::vector<Eigen::Matrix3d>* rotations) {
  if ((r - Eigen::Matrix3d::Identity()).norm() < 1e-9) return;  // identity is implied
  for (const auto& existing : *rotations)
    if ((existing - r).norm() < 1e-9) return;
  rotations->push_back(r);
}

void RejectUnknownSymmetryKeys(const json& value, std::initializer_list<const char*> known,
                               const std::string& prefix = "symmetry") {
  for (auto it = value.begin(); it != value.end(); ++it) {
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return it.key() == k; }))
      continue;
    std::string names;
    for (const char* k : known) names += names.empty() ? k : std::string(", ") + k;
    throw OptionError(JoinKey(prefix, it.key()), "unknown key (known here: " + names + ")");
  }
}

// {continuous: axis, discrete: [[9]...], half_turns_about: [axes], origin: point}
Symmetry ParseOwnForm(const json& value, double scale) {
  RejectUnknownSymmetryKeys(value, {"continuous", "discrete", "half_turns_about", "origin"});
  std::vector<Eigen::Matrix3d> rotations;
  if (value.contains("discrete")) {
    const json& list = value["discrete"];
    if (!list.is_array() || list.empty())
      Expected("symmetry.discrete", "expected a list of rotations (9 row-major values each)", list);
    for (size_t i = 0; i < list.size(); ++i)
      AddIfNew(ReadRotation9(list[i], "symmetry.discrete[" + std::to_string(i) + "]"), &rotations);
  }
  if (value.contains("half_turns_about")) {
    const json& list = value["half_turns_about"];
    if (!list.is_array() || list.empty())
      Expected("symmetry.half_turns_about", "expected a list of axes [x, y, z]", list);
    std::vector<Eigen::Vector3d> axes;
    for (size_t i = 0; i < list.size(); ++i)
      axes.push_back(ReadAxis(list[i], "symmetry.half_turns_about[" + std::to_string(i) + "]"));
    Symmetry half_turns;
    try {
      half_turns = Symmetry::HalfTurnsAbout(axes);
    } catch (const std::invalid_argument& e) {
      throw OptionError("symmetry.half_turns_about", e.what());
    }
    for (const auto& r : half_turns.rotations) AddIfNew(r, &rotations);
  }
  Symmetry symmetry;
  if (value.contains("continuous")) {
    symmetry = Symmetry::Continuous(ReadAxis(value["continuous"], "symmetry.continuous"));
  } else if (!rotations.empty()) {
    symmetry.kind = Symmetry::Kind::kDiscrete;
  } else {
    Expected("symmetry", "expected continuous, discrete or half_turns_about", value);
  }
  symmetry.rotations = std::move(rotations);
  if (value.contains("origin"))
    symmetry.origin = scale * ReadVector3(value["origin"], "symmetry.origin");
  return symmetry;
}

// BOP models_info: symmetries_continuous [{axis, offset}], symmetries_discrete [[16 values]].
// A transform x -> R x + t is a turn about a point o when t = (I - R) o; the point common to all
// of them (and on the continuous axis) becomes the origin. `prefix` is the key of `value` in
// errors ("symmetry" in a manifest, the object id in a models_info.json). An entry without any
// symmetry is an error inline (why write it?) but kNone in a models_info.json, where BOP lists
// every object.
Symmetry ParseBopForm(const json& value, double scale, const std::string& prefix, bool allow_none) {
  Symmetry symmetry;
  std::vector<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> constraints;  // A o = b
  if (value.contains("symmetries_continuous")) {
    const std::string list_key = JoinKey(prefix, "symmetries_continuous");
    const json& list = value["symmetries_continuous"];
    if (!list.is_array() || list.size() > 1)
      Expected(list_key,
               "expected a list with at most one {axis, offset} (several axes: use sphere)", list);
    if (list.size() == 1) {
      const std::string key = list_key + "[0]";
      const json& entry = list[0];
      if (!entry.is_object() || !entry.contains("axis"))
        Expected(key, "expected {axis: [x, y, z], offset: [x, y, z]}", entry);
      RejectUnknownSymmetryKeys(entry, {"axis", "offset"}, key);
      symmetry = Symmetry::Continuous(ReadAxis(entry["axis"], key + ".axis"));
      const Eigen::Vector3d offset =
          entry.contains("offset")
              ? Eigen::Vector3d(ReadVector3(entry["offset"], key + ".offset") * scale)
              : Eigen::Vector3d::Zero();
      // The origin lies on the axis through `offset`: (I - a a^T)(o - offset) = 0.
      const Eigen::Matrix3d across =
          Eigen::Matrix3d::Identity() - symmetry.axis * symmetry.axis.transpose();
      constraints.emplace_back(across, across * offset);
    }
  }
  if (value.contains("symmetries_discrete")) {
    const std::string list_key = JoinKey(prefix, "symmetries_discrete");
    const json& list = value["symmetries_discrete"];
    if (!list.is_array()) Expected(list_key, "expected a list of 4x4 transforms", list);
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string key = list_key + "[" + std::to_string(i) + "]";
      const std::vector<double> v =
          ReadNumbers(list[i], 16, key, "expected a 4x4 transform as 16 row-major values");
      // A projective or scaled last row would make the 3x4 part mean something else.
      if (std::abs(v[12]) > 1e-9 || std::abs(v[13]) > 1e-9 || std::abs(v[14]) > 1e-9 ||
          std::abs(v[15] - 1) > 1e-9) {
        throw OptionError(key, fmt::format("expected a rigid transform with last row 0 0 0 1, "
                                           "found {} {} {} {}",
                                           v[12], v[13], v[14], v[15]));
      }
      Eigen::Matrix3d m;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m(r, c) = v[4 * r + c];
      const Eigen::Matrix3d rotation = ToRotation(m, key);
      const Eigen::Vector3d translation = Eigen::Vector3d(v[3], v[7], v[11]) * scale;
      constraints.emplace_back(Eigen::Matrix3d::Identity() - rotation, translation);
      AddIfNew(rotation, &symmetry.rotations);
    }
  }
  if (symmetry.kind == Symmetry::Kind::kNone) {
    if (symmetry.rotations.empty()) {
      if (allow_none) return Symmetry::None();
      Expected(prefix, "expected symmetries_continuous or symmetries_discrete entries", value);
    }
    symmetry.kind = Symmetry::Kind::kDiscrete;
  }
  if (!constraints.empty()) {
    Eigen::MatrixXd a(3 * constraints.size(), 3);
    Eigen::VectorXd b(3 * constraints.size());
    for (size_t i = 0; i < constraints.size(); ++i) {
      a.block<3, 3>(3 * i, 0) = constraints[i].first;
      b.segment<3>(3 * i) = constraints[i].second;
    }
    const Eigen::Vector3d origin = a.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);
    const double residual = (a * origin - b).cwiseAbs().maxCoeff();
    if (residual > kOriginTolerance) {
      throw OptionError(prefix, fmt::format("expected symmetries about one common point, found "
                                            "translations {:.1f} mm away from any such point "
                                            "(evalrun symmetries carry no translation)",
                                            residual * 1000));
    }
    symmetry.origin = origin;
  }
  return symmetry;
}

bool HasExtension(const std::string& file, std::initializer_list<const char*> extensions) {
  std::string lower = file;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* ext : extensions) {
    const std::string e(ext);
    if (lower.size() > e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0)
      return true;
  }
  return false;
}

}  // namespace

std::string ToString(PrimitiveShape shape) {
  switch (shape) {
    case PrimitiveShape::kNone:
      return "none";
    case PrimitiveShape::kBox:
      return "box";
    case PrimitiveShape::kRoundedBox:
      return "rounded_box";
    case PrimitiveShape::kCylinder:
      return "cylinder";
    case PrimitiveShape::kCone:
      return "cone";
    case PrimitiveShape::kSphere:
      return "sphere";
    case PrimitiveShape::kTorus:
      return "torus";
  }
  return "none";
}

Symmetry ParseSymmetry(const json& value, double scale) {
  if (value.is_string()) {
    const std::string name = value.get<std::string>();
    if (name == "none") return Symmetry::None();
    if (name == "sphere") return Symmetry::Sphere();
    if (name == "cube") return Symmetry::Cube();
  } else if (value.is_object()) {
    const bool bop =
        value.contains("symmetries_continuous") || value.contains("symmetries_discrete");
    if (!bop) return ParseOwnForm(value, scale);
    RejectUnknownSymmetryKeys(value, {"symmetries_continuous", "symmetries_discrete"});
    return ParseBopForm(value, scale, "symmetry", /*allow_none=*/false);
  }
  Expected("symmetry",
           "expected none, sphere, cube, or an object with continuous, discrete, "
           "half_turns_about or BOP's symmetries_continuous/symmetries_discrete",
           value);
}

BopModelInfo ParseBopModelInfo(const json& entry, const std::string& key, double scale) {
  if (!entry.is_object())
    Expected(key, "expected an object {diameter, size_x, ..., symmetries_discrete}", entry);
  BopModelInfo info;
  // Only the symmetry keys and the sizes are read: models_info carries other keys (diameter,
  // min_x, ...) and tools add their own.
  info.symmetry = ParseBopForm(entry, scale, key, /*allow_none=*/true);
  const char* size_keys[] = {"size_x", "size_y", "size_z"};
  int sizes = 0;
  for (int i = 0; i < 3; ++i) {
    auto it = entry.find(size_keys[i]);
    if (it == entry.end()) continue;
    const std::string size_key = JoinKey(key, size_keys[i]);
    if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < 0)
      Expected(size_key, "expected a non-negative number (model units)", *it);
    info.size[i] = it->get<double>() * scale;
    ++sizes;
  }
  info.has_size = sizes == 3;
  return info;
}

namespace {

void CheckColor(const std::vector<int>& color) {
  if (color.empty()) return;
  if (color.size() != 3)
    throw OptionError("color", fmt::format("expected [r, g, b], found a list of {}", color.size()));
  for (int c : color)
    if (c < 0 || c > 255)
      throw OptionError("color", fmt::format("expected values in 0..255, found {}", c));
}

// Lengths and scales are bounded so that every product of them fits a float (the mesh's type):
// beyond it a cast is undefined, and an inf poisons every bound after it.
constexpr double kMaxLength = 1e6;

void CheckLength(const std::string& key, double value) {
  CheckPositive(key.c_str(), value);
  if (value > kMaxLength)
    throw OptionError(key, fmt::format("expected at most {:g}, found {:g}", kMaxLength, value));
}

// The dimensions of `shape` are positive (and at most kMaxLength), the others absent
// (ObjectEntry and ObjectPart).
template <typename T>
void CheckDimensions(const T& s, const std::string& owner) {
  const std::vector<std::pair<const char*, double>> lengths = {{"radius", s.radius},
                                                               {"height", s.height},
                                                               {"major_radius", s.major_radius},
                                                               {"minor_radius", s.minor_radius},
                                                               {"edge_radius", s.edge_radius}};
  std::vector<std::string> used;
  switch (s.shape) {
    case PrimitiveShape::kNone:
      break;
    case PrimitiveShape::kBox:
      used = {"extent"};
      break;
    case PrimitiveShape::kRoundedBox:
      used = {"extent", "edge_radius"};
      break;
    case PrimitiveShape::kCylinder:
    case PrimitiveShape::kCone:
      used = {"radius", "height"};
      break;
    case PrimitiveShape::kSphere:
      used = {"radius"};
      break;
    case PrimitiveShape::kTorus:
      used = {"major_radius", "minor_radius"};
      break;
  }
  const auto uses = [&used](const std::string& key) {
    return std::find(used.begin(), used.end(), key) != used.end();
  };
  for (const auto& [key, value] : lengths) {
    if (uses(key)) {
      CheckLength(key, value);
    } else if (value != 0) {
      throw OptionError(key, fmt::format("expected no {} for {}, found {}", key, owner, value));
    }
  }
  if (uses("extent")) {
    for (int i = 0; i < 3; ++i) CheckLength("extent[" + std::to_string(i) + "]", s.extent[i]);
  } else if (s.extent != Eigen::Vector3d::Zero()) {
    throw OptionError("extent", "expected no extent for " + owner + ", found one");
  }
  if (s.shape == PrimitiveShape::kRoundedBox && !(2 * s.edge_radius < s.extent.minCoeff())) {
    throw OptionError("edge_radius", fmt::format("expected less than half the smallest extent "
                                                 "({}), found {}",
                                                 s.extent.minCoeff() / 2, s.edge_radius));
  }
  if (s.shape == PrimitiveShape::kTorus && !(s.minor_radius < s.major_radius)) {
    throw OptionError("minor_radius", fmt::format("expected less than major_radius ({}) so the "
                                                  "torus does not cut itself, found {}",
                                                  s.major_radius, s.minor_radius));
  }
}

}  // namespace

void ObjectPart::Check() const {
  if (shape == PrimitiveShape::kNone)
    throw OptionError("shape", "expected the part's shape, found none");
  CheckDimensions(*this, "shape " + ToString(shape));
  CheckColor(color);
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(position[i]) <= kMaxLength))
      throw OptionError("position", fmt::format("expected values within +-{:g}, found {}",
                                                kMaxLength, position[i]));
    if (!std::isfinite(rotation_deg[i]))
      throw OptionError("rotation_deg", "expected finite angles");
  }
}

void ObjectEntry::Check() const {
  CheckFileName("id", id);  // it names folders of views and pictures
  for (char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.')
      throw OptionError("id", "expected letters, digits, '_', '-' or '.', found \"" + id + "\"");
  }
  CheckLength("scale", scale);

  if (!parts.empty()) {
    if (shape != PrimitiveShape::kNone || !file.empty())
      throw OptionError("parts", "expected parts, or a shape, or a file, found more than one");
  } else if (shape == PrimitiveShape::kNone) {
    if (file.empty())
      throw OptionError("shape", "expected a shape, parts or a file, found none of them");
    if (!HasExtension(file, {".obj", ".ply", ".pcd"}))
      throw OptionError("file", "expected a .obj, .ply or .pcd file, found \"" + file + "\"");
  } else if (!file.empty()) {
    throw OptionError("file", "expected either a shape or a file, found both");
  }
  const std::string owner = !parts.empty()                   ? "a compound of parts"
                            : shape == PrimitiveShape::kNone ? "a model file"
                                                             : "shape " + ToString(shape);
  CheckDimensions(*this, owner);
  CheckColor(color);
  if (!(splat_radius >= 0 && splat_radius < 1))
    throw OptionError("splat_radius",
                      fmt::format("expected metres in [0, 1), found {}", splat_radius));
  ParseSymmetry(symmetry, scale);  // validated here, so the key path reaches the error
  if (bop_obj_id < 0)
    throw OptionError(
        "bop_obj_id",
        fmt::format("expected a BOP object id (1, 2, ...; 0: none), found {}", bop_obj_id));
  if (bop_obj_id > 0 && !(symmetry.is_string() && symmetry.get<std::string>() == "none")) {
    throw OptionError("symmetry",
                      "expected either symmetry or bop_obj_id (which takes the symmetry from "
                      "models_info.json), found both");
  }
  if (!bop_models_info.empty() && bop_obj_id == 0)
    throw OptionError("bop_models_info",
                      "expected bop_obj_id beside it (which entry of the file), found none");
}

void ManifestOptions::Check() const {
  CheckNotEmpty("name", name);
  if (objects.empty()) throw OptionError("objects", "expected at least one object, found none");
  std::map<std::string, size_t> first_index;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].bop_obj_id > 0 && objects[i].bop_models_info.empty() && bop_models_info.empty())
      throw OptionError(fmt::format("objects[{}].bop_obj_id", i),
                        "expected bop_models_info (the manifest's or the object's) naming the "
                        "models_info.json it refers to, found none");
    const auto [it, inserted] = first_index.emplace(objects[i].id, i);
    if (!inserted) {
      throw OptionError(fmt::format("objects[{}].id", i),
                        fmt::format("expected a unique id, found \"{}\" again (first at "
                                    "objects[{}])",
                                    objects[i].id, it->second));
    }
  }
}

}  // namespace evalrun
