// BOP models_info.json symmetries (bop_models_info, bop_obj_id) and the model-scale sanity check
// of the catalog.

#include <chrono>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "dataset/catalog.h"
#include "dataset/manifest.h"
#include "expect_error.h"
#include "temp_folder.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::InputErrorOf;
using testing::TempFolder;

const std::string kBopFolder = std::string(EVALRUN_SOURCE_DIR) + "/tests/data/bop/";

// A closed box of `size` centred at `centre`, in whatever unit the numbers are.
std::string BoxObj(const Eigen::Vector3d& size, const Eigen::Vector3d& centre) {
  std::string obj;
  for (int x : {-1, 1})
    for (int y : {-1, 1})
      for (int z : {-1, 1})
        obj += fmt::format("v {} {} {}\n", centre.x() + x * size.x() / 2,
                           centre.y() + y * size.y() / 2, centre.z() + z * size.z() / 2);
  obj += "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n";
  return obj;
}

Eigen::Matrix3d Diagonal(double x, double y, double z) {
  return Eigen::Vector3d(x, y, z).asDiagonal().toDenseMatrix();
}

bool HasRotation(const Symmetry& s, const Eigen::Matrix3d& r) {
  for (const auto& candidate : s.rotations)
    if ((candidate - r).norm() < 1e-6) return true;
  return false;
}

TEST(BopModelsInfoTest, FixtureSymmetriesInMillimetresBecomeMetres) {
  const Catalog catalog = LoadCatalog(kBopFolder + "manifest.json");
  ASSERT_EQ(catalog.objects.size(), 3u);

  // Three half turns about axes through the box centre (10, 20, 30) mm; BOP's t = (I - R) c.
  const Symmetry& box = catalog.Find("box").symmetry;
  EXPECT_EQ(box.kind, Symmetry::Kind::kDiscrete);
  ASSERT_EQ(box.rotations.size(), 3u);
  EXPECT_TRUE(HasRotation(box, Diagonal(1, -1, -1)));
  EXPECT_TRUE(HasRotation(box, Diagonal(-1, 1, -1)));
  EXPECT_TRUE(HasRotation(box, Diagonal(-1, -1, 1)));
  EXPECT_LT((box.origin - Eigen::Vector3d(0.010, 0.020, 0.030)).norm(), 1e-7)
      << box.origin.transpose();
  // Printed BOP values (0.99999994) are snapped to exact rotations.
  for (const auto& r : box.rotations)
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // The mesh is in metres and its centre is where the symmetry turns.
  const Eigen::AlignedBox3f bounds = catalog.Find("box").mesh.Bounds();
  EXPECT_LT((bounds.center().cast<double>() - box.origin).norm(), 1e-6);

  const Symmetry& can = catalog.Find("can").symmetry;
  EXPECT_EQ(can.kind, Symmetry::Kind::kContinuous);
  EXPECT_TRUE(can.axis.isApprox(Eigen::Vector3d::UnitZ()));
  ASSERT_EQ(can.rotations.size(), 1u);  // the end-over-end flip beside the continuous axis
  EXPECT_TRUE(HasRotation(can, Diagonal(1, -1, -1)));
  EXPECT_LT(can.origin.norm(), 1e-9);

  // An entry without symmetry keys is an asymmetric object, not an error.
  EXPECT_EQ(catalog.Find("plain_box").symmetry.kind, Symmetry::Kind::kNone);
}

class BopManifestTest : public ::testing::Test {
 protected:
  // m.json in the temp folder: `extra` top-level keys, then the objects (a JSON list body).
  std::string Manifest(const std::string& objects, const std::string& extra = "") {
    return folder_.Write("m.json",
                         "{\"name\": \"t\", " + extra + "\"objects\": [" + objects + "]}");
  }
  // A models_info.json with one entry "1" for a 100 x 60 x 40 mm box, with `symmetry` keys.
  // Object 1's entry with `symmetry_keys` added (or replacing its own: a key may appear once).
  void ModelsInfo(const std::string& symmetry_keys, const std::string& name = "models_info.json") {
    nlohmann::json one = {{"diameter", 123.3}, {"size_x", 100}, {"size_y", 60}, {"size_z", 40}};
    if (!symmetry_keys.empty()) one.update(nlohmann::json::parse("{" + symmetry_keys + "}"));
    folder_.Write(
        name,
        nlohmann::json{{"1", one}, {"2", nlohmann::json::object()}, {"3", nlohmann::json::object()}}
            .dump());
  }
  void Expect(const std::string& objects, std::initializer_list<std::string> parts,
              const std::string& extra = R"("bop_models_info": "models_info.json", )") {
    const std::string path = Manifest(objects, extra);
    ExpectInputError([&] { LoadCatalog(path); }, parts);
  }
  void SetUp() override {
    folder_.Write("box_mm.obj", BoxObj({100, 60, 40}, {10, 20, 30}));
    folder_.Write("box_m.obj", BoxObj({0.1, 0.06, 0.04}, {0.01, 0.02, 0.03}));
  }
  TempFolder folder_;
};

constexpr const char* kBox =
    R"({"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 1})";
constexpr const char* kHalfTurnX =
    R"("symmetries_discrete": [[1, 0, 0, 0, 0, -1, 0, 40, 0, 0, -1, 60, 0, 0, 0, 1]])";

TEST_F(BopManifestTest, ScaleAndRecenterApplyToTheSymmetryAsToTheMesh) {
  ModelsInfo(kHalfTurnX);
  const auto origin = [&](const std::string& object) {
    const Catalog catalog =
        LoadCatalog(Manifest(object, R"("bop_models_info": "models_info.json", )"));
    const ObjectModel& model = catalog.objects.at(0);
    EXPECT_EQ(model.symmetry.kind, Symmetry::Kind::kDiscrete);
    // The half turn about x maps the mesh onto itself about the symmetry origin.
    const Eigen::Vector3d centre = model.mesh.Bounds().center().cast<double>();
    EXPECT_LT((model.symmetry.origin.tail<2>() - centre.tail<2>()).norm(), 1e-6);
    return model.symmetry.origin;
  };
  // Only y, z of the origin are fixed by a turn about x (x stays where least squares put it: 0).
  EXPECT_LT((origin(kBox).tail<2>() - Eigen::Vector2d(0.020, 0.030)).norm(), 1e-9);
  // Twice the scale: mesh and sizes both twice as large, so still consistent.
  EXPECT_LT(
      (origin(R"({"id": "box", "file": "box_mm.obj", "scale": 0.002, "bop_obj_id": 1})").tail<2>() -
       Eigen::Vector2d(0.040, 0.060))
          .norm(),
      1e-9);
  // Re-centred: the symmetry moves with the mesh.
  EXPECT_LT(origin(R"({"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 1,
                       "recenter": true})")
                .tail<2>()
                .norm(),
            1e-7);
}

TEST_F(BopManifestTest, AnObjectMayNameItsOwnModelsInfo) {
  std::filesystem::create_directories(folder_.Path("other"));
  ModelsInfo(kHalfTurnX, "other/models_info.json");
  ModelsInfo("");  // the manifest's: no symmetry for "1"
  const Catalog catalog = LoadCatalog(Manifest(
      std::string(kBox) + R"(, {"id": "own", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 1,
                                "bop_models_info": "other/models_info.json"})",
      R"("bop_models_info": "models_info.json", )"));
  EXPECT_EQ(catalog.Find("box").symmetry.kind, Symmetry::Kind::kNone);
  EXPECT_EQ(catalog.Find("own").symmetry.kind, Symmetry::Kind::kDiscrete);
}

TEST_F(BopManifestTest, MissingOrMalformedFilesNameTheManifestKeyAndTheFile) {
  Expect(kBox, {"m.json: bop_models_info: ", "absent.json", "cannot open"},
         R"("bop_models_info": "absent.json", )");
  folder_.Write("broken.json", "{\"1\": {\"size_x\": 100,,}}");
  Expect(kBox,
         {"m.json: bop_models_info: ", "broken.json", "expected a BOP models_info.json",
          "syntax error"},
         R"("bop_models_info": "broken.json", )");
  folder_.Write("list.json", "[1, 2, 3]");
  Expect(kBox,
         {"m.json: bop_models_info: ", "list.json", "keyed by object id", "found a list of 3"},
         R"("bop_models_info": "list.json", )");
  // The object's own key is named when it is the object's file that is missing.
  Expect(R"({"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 1,
             "bop_models_info": "gone.json"})",
         {"m.json: objects[0].bop_models_info: ", "gone.json", "cannot open"}, "");
}

TEST_F(BopManifestTest, AbsentObjectIdListsTheKnownOnes) {
  ModelsInfo(kHalfTurnX);
  const std::string path =
      Manifest(R"({"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 7})",
               R"("bop_models_info": "models_info.json", )");
  EXPECT_EQ(InputErrorOf([&] { LoadCatalog(path); }),
            path + ": objects[0].bop_obj_id: expected an object id of " +
                folder_.Path("models_info.json") + " (known: 1, 2, 3), found 7");
}

TEST_F(BopManifestTest, BadTransformsNameTheFileTheEntryAndTheObject) {
  const auto expect = [&](const std::string& keys, std::initializer_list<std::string> parts) {
    ModelsInfo(keys);
    Expect(kBox, parts);
  };
  // A rotation scaled by 2 is not rigid.
  expect(R"("symmetries_discrete": [[2, 0, 0, 0, 0, -2, 0, 40, 0, 0, -2, 60, 0, 0, 0, 1]])",
         {"models_info.json: 1.symmetries_discrete[0]: ", "rotation matrix", "orthonormal",
          "(object \"box\", objects[0].bop_obj_id of ", "m.json)"});
  expect(R"("symmetries_discrete": [[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1]])",
         {"1.symmetries_discrete[0]", "determinant -1"});
  expect(R"("symmetries_discrete": [[1, 0, 0, 0, 0, -1, 0, 40, 0, 0, -1, 60, 0, 0, 1, 1]])",
         {"1.symmetries_discrete[0]", "last row 0 0 0 1", "found 0 0 1 1"});
  expect(R"("symmetries_discrete": [[1, 0, 0, 0, 0, -1, 0, 40, 0, 0, -1, 60, 0, 0, 0]])",
         {"1.symmetries_discrete[0]", "16 row-major values"});
  expect(R"("symmetries_discrete": {"R": 1})", {"1.symmetries_discrete", "list of 4x4"});
  expect(R"("symmetries_continuous": [{"axis": [0, 0, 0], "offset": [0, 0, 0]}])",
         {"1.symmetries_continuous[0].axis", "non-zero"});
  expect(R"("symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0], "angle": 1}])",
         {"1.symmetries_continuous[0].angle", "unknown key"});
  // Two half turns about parallel axes 9 mm apart: no common point to turn about.
  expect(R"("symmetries_discrete": [[-1, 0, 0, 20, 0, -1, 0, 40, 0, 0, 1, 0, 0, 0, 0, 1],
                                    [-1, 0, 0, 38, 0, -1, 0, 40, 0, 0, 1, 0, 0, 0, 0, 1]])",
         {"models_info.json: 1: ", "one common point"});
  expect(R"("size_x": "big")", {"1.size_x", "non-negative number"});
  // An entry that is not an object.
  folder_.Write("models_info.json", R"({"1": [1, 2]})");
  Expect(kBox, {"models_info.json: 1: ", "expected an object"});
}

TEST_F(BopManifestTest, ManifestMistakesAroundBopKeys) {
  ModelsInfo(kHalfTurnX);
  Expect(kBox, {"m.json: objects[0].bop_obj_id: ", "expected bop_models_info"}, "");
  Expect(R"({"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": 1,
             "symmetry": "cube"})",
         {"objects[0].symmetry", "either symmetry or bop_obj_id"});
  Expect(R"({"id": "box", "file": "box_mm.obj", "scale": 0.001, "bop_obj_id": -3})",
         {"objects[0].bop_obj_id", "found -3"});
  Expect(R"({"id": "box", "file": "box_mm.obj", "scale": 0.001,
             "bop_models_info": "models_info.json"})",
         {"objects[0].bop_models_info", "expected bop_obj_id beside it"}, "");
}

TEST_F(BopManifestTest, SizesThatDisagreeWithTheModelAreCaught) {
  ModelsInfo(kHalfTurnX);
  // The model file in metres (scale 1) while models_info is in millimetres: 1000 times off.
  Expect(R"({"id": "box", "file": "box_m.obj", "bop_obj_id": 1})",
         {"m.json: objects[0].bop_obj_id: ",
          "models_info.json gives object 1 a size of 100 x 60 x 40 m",
          "box_m.obj spans 100 x 60 x 40 mm", "1000 times the model", "share units"});
  // Same units, another object's entry.
  folder_.Write("small_mm.obj", BoxObj({50, 30, 20}, {0, 0, 0}));
  Expect(R"({"id": "box", "file": "small_mm.obj", "scale": 0.001, "bop_obj_id": 1})",
         {"objects[0].bop_obj_id", "small_mm.obj spans 50 x 30 x 20 mm",
          "is bop_obj_id the right entry"});
  // Entries without sizes are not checked: "2" is empty.
  EXPECT_NO_THROW(LoadCatalog(
      Manifest(R"({"id": "box", "file": "small_mm.obj", "scale": 0.001, "bop_obj_id": 2})",
               R"("bop_models_info": "models_info.json", )")));
}

TEST_F(BopManifestTest, ParseBopModelInfoReadsSizesAndSymmetry) {
  const nlohmann::json entry = nlohmann::json::parse(
      R"({"diameter": 100, "min_x": -30, "size_x": 60, "size_y": 60, "size_z": 80,
          "symmetries_continuous": [{"axis": [0, 0, 2], "offset": [5, 5, 0]}]})");
  const BopModelInfo info = ParseBopModelInfo(entry, "2", 0.001);
  EXPECT_TRUE(info.has_size);
  EXPECT_TRUE(info.size.isApprox(Eigen::Vector3d(0.06, 0.06, 0.08)));
  EXPECT_EQ(info.symmetry.kind, Symmetry::Kind::kContinuous);
  EXPECT_TRUE(info.symmetry.axis.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_LT((info.symmetry.origin.head<2>() - Eigen::Vector2d(0.005, 0.005)).norm(), 1e-12);
  EXPECT_FALSE(ParseBopModelInfo(nlohmann::json::object({{"size_x", 1}}), "3", 1).has_size);
  try {
    ParseBopModelInfo(nlohmann::json::parse(R"({"symmetries_continuous": [{}]})"), "4", 1);
    ADD_FAILURE() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "4.symmetries_continuous[0]");
  }
}

// The scale sanity check: a model in millimetres read as metres (or the reverse) is rejected
// with the unit it is probably in and the scale to write. As for a broken mesh, the catalog
// load fails: the run must not start on a speck or a room-sized object.
TEST_F(BopManifestTest, ModelScaledByAThousandSaysWhichUnitAndScale) {
  // A 10 cm box written in millimetres: 100 x 60 x 40 units at scale 1 spans 123 m.
  const std::string big = Manifest(R"({"id": "ok", "shape": "sphere", "radius": 0.05},
                                      {"id": "box", "file": "box_mm.obj"})");
  ExpectInputError([&] { LoadCatalog(big); },
                   {big + ": objects[1].scale: ", "box_mm.obj spans 123.3 m",
                    "is it in millimetres? set \"scale\": 0.001", "off by 1000"});
  // The reverse: a model in metres given scale 0.001 spans 0.123 mm.
  const std::string tiny = Manifest(R"({"id": "box", "file": "box_m.obj", "scale": 0.001})");
  ExpectInputError([&] { LoadCatalog(tiny); }, {"objects[0].scale: ", "box_m.obj spans 0.123 mm",
                                                "is it in metres? set \"scale\": 1 "});
  // 2 mm is the smallest object accepted, 20 m the largest.
  folder_.Write("grain.obj", BoxObj({0.0015, 0.0005, 0.0005}, {0, 0, 0}));
  ExpectInputError([&] { LoadCatalog(Manifest(R"({"id": "g", "file": "grain.obj"})")); },
                   {"grain.obj spans 1.66 mm", "real objects span 2 mm to 20 m"});
  folder_.Write("rice.obj", BoxObj({0.005, 0.002, 0.002}, {0, 0, 0}));
  EXPECT_NO_THROW(LoadCatalog(Manifest(R"({"id": "r", "file": "rice.obj"})")));
  folder_.Write("hall.obj", BoxObj({15, 10, 5}, {0, 0, 0}));
  EXPECT_NO_THROW(LoadCatalog(Manifest(R"({"id": "h", "file": "hall.obj"})")));
}

// Generated shapes in millimetres without a scale are caught before they are tessellated (a
// 5 km sphere at 0.05 mm chord error would take minutes and gigabytes).
TEST_F(BopManifestTest, GeneratedShapesAreCheckedBeforeTessellating) {
  const auto start = std::chrono::steady_clock::now();
  ExpectInputError(
      [&] { LoadCatalog(Manifest(R"({"id": "s", "shape": "sphere", "radius": 5000})")); },
      {"objects[0].scale: ", "generated:sphere spans at least 10 km", "set \"scale\": 0.001"});
  ExpectInputError(
      [&] {
        LoadCatalog(Manifest(R"({"id": "c", "parts": [
            {"shape": "box", "extent": [0.1, 0.1, 0.1]},
            {"shape": "cylinder", "radius": 1500, "height": 8000, "position": [0, 0, 1]}]})"));
      },
      {"objects[0].scale: ", "a part of the compound spans at least 8544 m"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  // Past the quick bound, the tessellated box is checked as a file is: a sphere 19 m across
  // has a 33 m bounding-box diagonal (a coarse tessellation keeps this test fast).
  ExpectInputError(
      [&] {
        LoadCatalog(Manifest(R"({"id": "s", "shape": "sphere", "radius": 9.5})",
                             R"("tessellation": {"max_chord_error": 0.01}, )"));
      },
      {"generated:sphere spans 3", " m (bounding-box diagonal after scale 1)",
       "is it in millimetres?"});
}

}  // namespace
}  // namespace evalrun
