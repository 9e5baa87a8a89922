#include "dataset/catalog.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "config/fields.h"
#include "dataset/manifest.h"
#include "expect_error.h"
#include "temp_folder.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::FixturePath;
using testing::InputErrorOf;
using testing::TempFolder;

const std::string kPrimitives = std::string(EVALRUN_SOURCE_DIR) + "/datasets/primitives49.json";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Primitives49Test, SevenShapesTimesSevenColours) {
  const Catalog catalog = LoadCatalog(kPrimitives);
  EXPECT_EQ(catalog.name, "primitives49");
  ASSERT_EQ(catalog.objects.size(), 49u);
  const std::vector<std::string> shapes = {"cylinder", "cube",  "cone", "plane",
                                           "sphere",   "torus", "die"};
  const std::vector<std::pair<std::string, Rgb8>> colours = {
      {"red", {255, 0, 0}},      {"orange", {255, 128, 0}}, {"yellow", {255, 255, 0}},
      {"green", {0, 255, 0}},    {"blue", {0, 0, 255}},     {"purple", {170, 0, 255}},
      {"white", {255, 255, 255}}};
  std::set<uint64_t> hashes;
  for (const auto& shape : shapes) {
    for (const auto& [name, rgb] : colours) {
      const ObjectModel& object = catalog.Find(shape + "_" + name);
      EXPECT_EQ(object.mesh.base_color, rgb) << object.id;
      EXPECT_TRUE(object.mesh.colors.empty());
      EXPECT_FALSE(object.mesh.texture);
      EXPECT_EQ(object.source.rfind("generated:", 0), 0u) << object.source;
      hashes.insert(object.content_hash);
    }
  }
  EXPECT_EQ(hashes.size(), 49u);  // colour and shape both reach the hash
}

TEST(Primitives49Test, DimensionsAndSymmetriesAsSpecified) {
  const Catalog catalog = LoadCatalog(kPrimitives);
  struct Expected {
    const char* id;
    Eigen::Vector3f extent;
    Symmetry::Kind kind;
    size_t rotations;
  };
  const Expected expected[] = {
      {"cylinder_red", {0.08f, 0.08f, 0.12f}, Symmetry::Kind::kContinuous, 1},
      {"cube_red", {0.08f, 0.08f, 0.08f}, Symmetry::Kind::kDiscrete, 23},
      {"cone_red", {0.10f, 0.10f, 0.10f}, Symmetry::Kind::kContinuous, 0},
      {"plane_red", {0.12f, 0.12f, 0.005f}, Symmetry::Kind::kDiscrete, 3},
      {"sphere_red", {0.10f, 0.10f, 0.10f}, Symmetry::Kind::kSphere, 0},
      {"torus_red", {0.14f, 0.14f, 0.04f}, Symmetry::Kind::kContinuous, 1},
      {"die_red", {0.08f, 0.08f, 0.08f}, Symmetry::Kind::kDiscrete, 23},
  };
  for (const auto& e : expected) {
    const ObjectModel& object = catalog.Find(e.id);
    const Eigen::AlignedBox3f box = object.mesh.Bounds();
    EXPECT_LT((box.sizes() - e.extent).norm(), 1e-6) << e.id << ": " << box.sizes().transpose();
    EXPECT_LT(box.center().norm(), 1e-6) << e.id;
    EXPECT_EQ(object.symmetry.kind, e.kind) << e.id;
    EXPECT_EQ(object.symmetry.rotations.size(), e.rotations) << e.id;
    if (e.kind == Symmetry::Kind::kContinuous) {
      EXPECT_EQ(object.symmetry.axis, Eigen::Vector3d::UnitZ()) << e.id;
    }
  }
  // The flip of cylinder and torus is the half turn about x.
  EXPECT_TRUE(catalog.Find("torus_red")
                  .symmetry.rotations[0]
                  .isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  // Same colour, different shape: the die is told from the cube by geometry alone.
  const ObjectModel& cube = catalog.Find("cube_orange");
  const ObjectModel& die = catalog.Find("die_orange");
  EXPECT_EQ(cube.mesh.base_color, die.mesh.base_color);
  EXPECT_NE(cube.content_hash, die.content_hash);
  EXPECT_EQ(cube.source, "generated:box");
  EXPECT_EQ(die.source, "generated:rounded_box");
}

TEST(CatalogTest, LoadsOnlyTheListedIdsInManifestOrder) {
  const Catalog catalog = LoadCatalog(kPrimitives, {"torus_white", "cube_red", "cube_red"});
  ASSERT_EQ(catalog.objects.size(), 2u);
  EXPECT_EQ(catalog.objects[0].id, "cube_red");
  EXPECT_EQ(catalog.objects[1].id, "torus_white");
  ExpectInputError([] { LoadCatalog(kPrimitives, {"sphere_pink"}); },
                   {"primitives49.json", "\"sphere_pink\"", "known: cylinder_red", "die_white"});
  ExpectInputError([&] { catalog.Find("sphere_red"); },
                   {"\"sphere_red\"", "known: cube_red, torus_white"});
}

TEST(CatalogTest, HashesAreStableAcrossLoads) {
  const Catalog a = LoadCatalog(kPrimitives, {"sphere_red", "die_blue"});
  const Catalog b = LoadCatalog(kPrimitives, {"sphere_red", "die_blue"});
  for (size_t i = 0; i < a.objects.size(); ++i)
    EXPECT_EQ(a.objects[i].content_hash, b.objects[i].content_hash);
}

TEST(CatalogTest, YamlManifestOverFixtureFiles) {
  const Catalog catalog = LoadCatalog(FixturePath("manifest.yaml"));
  ASSERT_EQ(catalog.objects.size(), 3u);
  const ObjectModel& quad = catalog.Find("quad");
  EXPECT_NEAR(quad.mesh.Bounds().sizes().x(), 0.1f, 1e-7);  // 1 unit at scale 0.1
  EXPECT_TRUE(quad.mesh.texture);
  EXPECT_NE(quad.source.find("tests/data/dataset/textured_quad.obj"), std::string::npos);
  const ObjectModel& tetrahedron = catalog.Find("tetrahedron");
  EXPECT_EQ(tetrahedron.symmetry.kind, Symmetry::Kind::kDiscrete);
  ASSERT_EQ(tetrahedron.symmetry.rotations.size(), 1u);
  EXPECT_EQ(tetrahedron.mesh.colors.size(), 4u);
  const ObjectModel& ball = catalog.Find("ball");
  EXPECT_NEAR(ball.mesh.Bounds().sizes().x(), 0.1f, 1e-6);  // radius 5 at scale 0.01
  EXPECT_EQ(ball.mesh.base_color, (Rgb8{10, 20, 30}));
  EXPECT_EQ(ball.symmetry.kind, Symmetry::Kind::kSphere);
}

class ManifestTest : public ::testing::Test {
 protected:
  // A manifest with the given objects (a JSON list body) in the temp folder.
  std::string Manifest(const std::string& objects, const std::string& extra = "") {
    return folder_.Write("m.json",
                         "{\"name\": \"t\", " + extra + "\"objects\": [" + objects + "]}");
  }
  std::string ErrorFor(const std::string& objects) {
    const std::string path = Manifest(objects);
    return InputErrorOf([&] { LoadCatalog(path); });
  }
  TempFolder folder_;
};

TEST_F(ManifestTest, ScaleErrorMatchesTheDocumentedFormat) {
  const std::string path = Manifest(
      R"({"id": "a", "shape": "sphere", "radius": 0.05},
         {"id": "b", "shape": "sphere", "radius": 0.05},
         {"id": "c", "shape": "sphere", "radius": 0.05, "scale": -1})");
  EXPECT_EQ(InputErrorOf([&] { LoadCatalog(path); }),
            path + ": objects[2].scale: expected a positive number, found -1");
}

// A scale or length whose product with the model's coordinates leaves a float's range (the
// mesh's type) would be an undefined cast; they are bounded at 1e6.
TEST_F(ManifestTest, LengthsAndScalesFitAFloat) {
  EXPECT_NE(ErrorFor(R"({"id": "a", "shape": "sphere", "radius": 0.05, "scale": 1e300})")
                .find("objects[0].scale: expected at most 1e+06, found 1e+300"),
            std::string::npos);
  EXPECT_NE(ErrorFor(R"({"id": "a", "shape": "box", "extent": [1, 1e40, 1]})")
                .find("objects[0].extent[1]: expected at most 1e+06"),
            std::string::npos);
  EXPECT_NE(ErrorFor(R"({"id": "a", "parts": [{"shape": "sphere", "radius": 1,
                                               "position": [0, 0, 1e39]}]})")
                .find("objects[0].parts[0].position: expected values within +-1e+06"),
            std::string::npos);
}

TEST_F(ManifestTest, ManifestMistakesNameTheKey) {
  const auto expect = [&](const std::string& objects, std::initializer_list<std::string> parts) {
    const std::string path = Manifest(objects);
    ExpectInputError([&] { LoadCatalog(path); }, parts);
  };
  expect(R"({"id": "a", "shape": "pyramid", "radius": 1})",
         {"m.json", "objects[0].shape", "expected one of box, rounded_box", "\"pyramid\""});
  expect(R"({"id": "a"})", {"objects[0].shape", "expected a shape, parts or a file"});
  expect(R"({"id": "a", "parts": [{"radius": 0.05}]})",
         {"objects[0].parts[0].shape", "expected the part's shape"});
  expect(R"({"id": "a", "parts": [{"shape": "sphere", "radius": 0.05, "height": 1}]})",
         {"objects[0].parts[0].height", "no height for shape sphere"});
  expect(R"({"id": "a", "shape": "sphere", "radius": 0.05,
             "parts": [{"shape": "sphere", "radius": 0.05}]})",
         {"objects[0].parts", "found more than one"});
  expect(R"({"id": "a", "parts": [{"shape": "sphere", "radius": 0.05, "color": [1, 2]}]})",
         {"objects[0].parts[0].color", "[r, g, b]"});
  expect(R"({"id": "a", "shape": "sphere", "radius": 1, "file": "x.obj"})",
         {"objects[0].file", "found both"});
  expect(R"({"id": "a", "shape": "sphere", "radius": 0.05, "colour": [1, 2, 3]})",
         {"objects[0].colour", "unknown key"});
  expect(R"({"id": "a", "shape": "sphere", "radius": "big"})",
         {"objects[0].radius", "expected a number"});
  expect(R"({"id": "a", "shape": "sphere", "radius": 0.05, "height": 0.1})",
         {"objects[0].height", "no height for shape sphere"});
  expect(R"({"id": "a", "shape": "cylinder", "radius": 0.05})",
         {"objects[0].height", "expected a positive number, found 0"});
  expect(R"({"id": "a", "shape": "box", "extent": [0.1, 0, 0.1]})", {"objects[0].extent[1]"});
  expect(R"({"id": "a", "shape": "torus", "major_radius": 0.02, "minor_radius": 0.05})",
         {"objects[0].minor_radius", "less than major_radius"});
  expect(R"({"id": "a", "shape": "rounded_box", "extent": [0.1, 0.1, 0.1], "edge_radius": 0.06})",
         {"objects[0].edge_radius"});
  expect(R"({"id": "a", "shape": "sphere", "radius": 0.05, "color": [1, 2, 300]})",
         {"objects[0].color", "0..255", "300"});
  expect(R"({"id": "a", "shape": "sphere", "radius": 0.05, "color": [1, 2]})",
         {"objects[0].color", "[r, g, b]"});
  expect(R"({"id": "a b", "shape": "sphere", "radius": 0.05})", {"objects[0].id", "\"a b\""});
  expect(
      R"({"id": "a", "shape": "sphere", "radius": 0.05}, {"id": "a", "shape": "sphere", "radius": 0.05})",
      {"objects[1].id", "unique", "objects[0]"});
  expect(R"({"id": "a", "file": "model.stl"})", {"objects[0].file", ".obj, .ply or .pcd"});
  expect("", {"objects", "at least one object"});
}

// A compound: each part placed (rotated about its centre, then moved) and coloured by vertex.
TEST_F(ManifestTest, PartsArePlacedColouredAndJoined) {
  const std::string path = Manifest(
      R"({"id": "button", "color": [255, 255, 0], "parts": [
           {"shape": "box", "extent": [0.1, 0.1, 0.04], "position": [0, 0, 0.02]},
           {"shape": "cylinder", "radius": 0.02, "height": 0.1, "position": [0.2, 0, 0.05],
            "rotation_deg": [90, 0, 0], "color": [255, 0, 0]}]})");
  const Catalog catalog = LoadCatalog(path);
  const ObjectModel& object = catalog.Find("button");
  const Mesh& mesh = object.mesh;
  ASSERT_EQ(mesh.colors.size(), mesh.positions.size());
  const Eigen::AlignedBox3f bounds = mesh.Bounds();
  // Box from z 0 to 0.04, x ±0.05; the cylinder lies along y after the turn about x: y ±0.05,
  // z 0.03..0.07, x 0.18..0.22.
  EXPECT_NEAR(bounds.min().x(), -0.05, 1e-5);
  EXPECT_NEAR(bounds.max().x(), 0.22, 1e-4);
  EXPECT_NEAR(bounds.min().z(), 0.0, 1e-5);
  EXPECT_NEAR(bounds.max().z(), 0.07, 1e-4);
  EXPECT_NEAR(bounds.max().y(), 0.05, 1e-4);
  size_t red = 0, yellow = 0;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Rgb8& c = mesh.colors[i];
    if (c == Rgb8{255, 0, 0}) {
      ++red;
      EXPECT_GT(mesh.positions[i].x(), 0.17f);
    } else if (c == Rgb8{255, 255, 0}) {
      ++yellow;
      EXPECT_LT(mesh.positions[i].x(), 0.06f);
    } else {
      ADD_FAILURE() << "vertex colour " << int(c[0]) << "," << int(c[1]) << "," << int(c[2]);
    }
  }
  EXPECT_GT(red, 0u);
  EXPECT_GT(yellow, 0u);
  // The cylinder's normals turned with it: along y on its caps (at y = ±0.05), radial in the
  // xz-plane on its side.
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    if (mesh.colors[i] != Rgb8{255, 0, 0}) continue;
    const Eigen::Vector3f& n = mesh.normals[i];
    if (std::abs(n.y()) > 0.999f) {
      EXPECT_NEAR(std::abs(mesh.positions[i].y()), 0.05f, 1e-5f);
    } else {
      EXPECT_NEAR(n.y(), 0.0f, 1e-5f);
    }
  }

  // The content hash follows a part's placement and colour.
  const std::string moved =
      folder_.Write("moved.json", R"({"name": "t", "objects": [{"id": "button", "parts": [
           {"shape": "box", "extent": [0.1, 0.1, 0.04], "position": [0, 0, 0.021]}]}]})");
  const std::string same =
      folder_.Write("same.json", R"({"name": "t", "objects": [{"id": "button", "parts": [
           {"shape": "box", "extent": [0.1, 0.1, 0.04], "position": [0, 0, 0.02]}]}]})");
  EXPECT_NE(LoadCatalog(moved).objects[0].content_hash, LoadCatalog(same).objects[0].content_hash);
}

TEST(FurnitureTest, SixLargeObjectsAtRealScale) {
  const Catalog catalog = LoadCatalog(std::string(EVALRUN_SOURCE_DIR) + "/datasets/furniture.json");
  ASSERT_EQ(catalog.objects.size(), 6u);
  for (const ObjectModel& object : catalog.objects) {
    const Eigen::Vector3f size = object.mesh.Bounds().sizes();
    EXPECT_GT(size.maxCoeff(), 0.5f) << object.id;  // large: at least half a metre
    EXPECT_LT(size.maxCoeff(), 2.5f) << object.id;
    EXPECT_LT(object.mesh.Bounds().center().norm(), 1e-4f) << object.id;  // recentred
  }
}

TEST_F(ManifestTest, SymmetryForms) {
  const auto load = [&](const std::string& symmetry, double scale = 1) {
    const std::string path =
        Manifest(R"({"id": "a", "shape": "sphere", "radius": 0.05, "scale": )" +
                 std::to_string(scale) + R"(, "symmetry": )" + symmetry + "}");
    return LoadCatalog(path).objects.at(0).symmetry;
  };
  EXPECT_EQ(load("\"none\"").kind, Symmetry::Kind::kNone);
  EXPECT_EQ(load("\"cube\"").rotations.size(), 23u);
  const Symmetry box = load(R"({"half_turns_about": [[1, 0, 0], [0, 1, 0]]})");
  EXPECT_EQ(box.kind, Symmetry::Kind::kDiscrete);
  EXPECT_EQ(box.rotations.size(), 3u);  // x, y and their product z
  // Found by tests/fuzz: half turns about axes 50 degrees apart generate an infinite group
  // (the closure ran for ever); 45 degrees gives the dihedral group of 8.
  ExpectInputError([&] { load(R"({"half_turns_about": [[1, 0, 0], [0.6428, 0.7660, 0]]})"); },
                   {"symmetry.half_turns_about", "finite group of at most 360"});
  EXPECT_EQ(load(R"({"half_turns_about": [[1, 0, 0], [1, 1, 0]]})").rotations.size(), 7u);
  const Symmetry axis = load(R"({"continuous": [0, 2, 0], "origin": [1, 2, 3]})", 0.5);
  EXPECT_EQ(axis.kind, Symmetry::Kind::kContinuous);
  EXPECT_TRUE(axis.axis.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(axis.origin.isApprox(Eigen::Vector3d(0.5, 1, 1.5)));  // scaled to metres
  // Identity is implied and dropped; printed values are snapped to an exact rotation.
  const Symmetry discrete =
      load(R"({"discrete": [[1, 0, 0, 0, 1, 0, 0, 0, 1], [-1, 0, 0, 0, -1.00001, 0, 0, 0, 1]]})");
  ASSERT_EQ(discrete.rotations.size(), 1u);
  EXPECT_NEAR(
      (discrete.rotations[0].transpose() * discrete.rotations[0] - Eigen::Matrix3d::Identity())
          .norm(),
      0, 1e-12);
}

TEST_F(ManifestTest, BopSymmetriesInMillimetres) {
  // A BOP model in millimetres (scale 0.001): continuous about the vertical line through
  // (10, 20, 0) mm, plus a half turn about the x-parallel line through that point, which BOP
  // writes as R = diag(1, -1, -1) with t = (I - R) o = (0, 40, 0) mm.
  const std::string path = Manifest(
      R"({"id": "a", "shape": "sphere", "radius": 50, "scale": 0.001, "symmetry": {
           "symmetries_continuous": [{"axis": [0, 0, 1], "offset": [10, 20, 0]}],
           "symmetries_discrete": [[1, 0, 0, 0, 0, -1, 0, 40, 0, 0, -1, 0, 0, 0, 0, 1]]}})");
  const Symmetry s = LoadCatalog(path).objects.at(0).symmetry;
  EXPECT_EQ(s.kind, Symmetry::Kind::kContinuous);
  ASSERT_EQ(s.rotations.size(), 1u);
  EXPECT_TRUE(s.rotations[0].isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
  // t = (I - R) o: (0, 40, 0) mm from o = (10, 20, 0) mm.
  EXPECT_LT((s.origin - Eigen::Vector3d(0.010, 0.020, 0)).norm(), 1e-9) << s.origin.transpose();
}

TEST_F(ManifestTest, BadSymmetries) {
  const auto expect = [&](const std::string& symmetry, std::initializer_list<std::string> parts) {
    const std::string path =
        Manifest(R"({"id": "a", "shape": "sphere", "radius": 0.05, "symmetry": )" + symmetry + "}");
    ExpectInputError([&] { LoadCatalog(path); }, parts);
  };
  expect("\"cylinder\"", {"objects[0].symmetry", "expected none, sphere, cube"});
  expect(R"({"continuous": [0, 0, 0]})", {"objects[0].symmetry.continuous", "non-zero"});
  expect(R"({"continuous": [0, 0, 1], "flip": true})", {"objects[0].symmetry.flip", "unknown key"});
  expect(R"({"discrete": [[1, 0, 0, 0, 1, 0, 0, 0]]})", {"objects[0].symmetry.discrete[0]", "9"});
  expect(R"({"discrete": [[1, 0, 0, 0, 1, 0, 0, 0, -1]]})",
         {"objects[0].symmetry.discrete[0]", "rotation matrix", "determinant -1"});
  expect(R"({"discrete": [[2, 0, 0, 0, 1, 0, 0, 0, 1]]})", {"symmetry.discrete[0]", "orthonormal"});
  expect(R"({"symmetries_discrete": [[-1, 0, 0, 5, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
                                      [1, 0, 0, 0, 0, -1, 0, 9, 0, 0, -1, 0, 0, 0, 0, 1]]})",
         {"objects[0].symmetry", "one common point"});
  expect(R"({"symmetries_continuous": [{"axis": [0, 0, 1]}, {"axis": [0, 1, 0]}]})",
         {"symmetry.symmetries_continuous", "use sphere"});
}

TEST_F(ManifestTest, ModelFileProblemsNameTheFile) {
  folder_.Write("big.obj", "v 0 0 0\nv 1000 0 0\nv 0 1000 0\nf 1 2 3\n");
  ExpectInputError([&] { LoadCatalog(Manifest(R"({"id": "a", "file": "big.obj"})")); },
                   {"m.json", "objects[0].scale", "big.obj", "off by 1000", "0.001"});
  folder_.Write("tiny.obj", "v 0 0 0\nv 0.0001 0 0\nv 0 0.0001 0\nf 1 2 3\n");
  ExpectInputError([&] { LoadCatalog(Manifest(R"({"id": "a", "file": "tiny.obj"})")); },
                   {"objects[0].scale", "tiny.obj", "off by 1000"});
  ExpectInputError([&] { LoadCatalog(Manifest(R"({"id": "a", "file": "absent.obj"})")); },
                   {"absent.obj", "cannot open"});
  // A colour override would hide the texture; a splat radius means nothing for a mesh.
  const std::string quad = FixturePath("textured_quad.obj");
  ExpectInputError(
      [&] {
        LoadCatalog(Manifest(R"({"id": "a", "file": ")" + quad +
                             R"(", "scale": 0.1, "color": [1, 2, 3]})"));
      },
      {"objects[0].color", "texture"});
  ExpectInputError(
      [&] {
        LoadCatalog(Manifest(R"({"id": "a", "file": ")" + quad +
                             R"(", "scale": 0.1, "splat_radius": 0.002})"));
      },
      {"objects[0].splat_radius", "mesh"});
  // With several bad objects, the first in manifest order is reported.
  folder_.Write("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectInputError(
      [&] {
        LoadCatalog(
            Manifest(R"({"id": "a", "file": "nan.obj"}, {"id": "b", "file": "absent.obj"})"));
      },
      {"nan.obj", "line 1"});
}

TEST_F(ManifestTest, ContentHashFollowsEverythingThatShapesTheMesh) {
  const auto hash = [&](const std::string& object) {
    return LoadCatalog(Manifest(object)).objects.at(0).content_hash;
  };
  const uint64_t base = hash(R"({"id": "a", "shape": "sphere", "radius": 0.05})");
  EXPECT_EQ(hash(R"({"id": "renamed", "shape": "sphere", "radius": 0.05})"), base);
  EXPECT_EQ(hash(R"({"id": "a", "shape": "sphere", "radius": 0.05, "symmetry": "sphere"})"), base);
  EXPECT_NE(hash(R"({"id": "a", "shape": "sphere", "radius": 0.06})"), base);
  EXPECT_NE(hash(R"({"id": "a", "shape": "sphere", "radius": 0.05, "scale": 1.01})"), base);
  EXPECT_NE(hash(R"({"id": "a", "shape": "sphere", "radius": 0.05, "color": [1, 2, 3]})"), base);
  const std::string fine = Manifest(R"({"id": "a", "shape": "sphere", "radius": 0.05})",
                                    R"("tessellation": {"max_chord_error": 0.00002}, )");
  EXPECT_NE(LoadCatalog(fine).objects.at(0).content_hash, base);

  // Files: the model's bytes and scale count, the path does not.
  folder_.Write("t.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  folder_.Write("copy.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  const uint64_t file = hash(R"({"id": "a", "file": "t.obj"})");
  EXPECT_EQ(hash(R"({"id": "a", "file": "copy.obj"})"), file);
  EXPECT_NE(hash(R"({"id": "a", "file": "t.obj", "scale": 2})"), file);
  EXPECT_NE(hash(R"({"id": "a", "file": "t.obj", "recenter": true})"), file);
  folder_.Write("t.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.2 0\nf 1 2 3\n");
  EXPECT_NE(hash(R"({"id": "a", "file": "t.obj"})"), file);
}

TEST_F(ManifestTest, RecenterMovesTheBoundingBoxCentreToTheOrigin) {
  folder_.Write("off.obj", "v 1 1 1\nv 1.1 1 1\nv 1 1.1 1\nf 1 2 3\n");
  const Catalog catalog =
      LoadCatalog(Manifest(R"({"id": "a", "file": "off.obj", "recenter": true})"));
  EXPECT_LT(catalog.objects[0].mesh.Bounds().center().norm(), 1e-6);
}

TEST_F(ManifestTest, PathsAreRelativeToTheManifest) {
  std::filesystem::create_directories(folder_.Path("models"));
  folder_.Write("models/t.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  const Catalog catalog = LoadCatalog(Manifest(R"({"id": "a", "file": "models/t.obj"})"));
  EXPECT_EQ(catalog.objects[0].source, folder_.Path("models/t.obj"));
  EXPECT_EQ(catalog.manifest_path, folder_.Path("m.json"));
}

TEST_F(ManifestTest, FilesOfAnExtendedManifestStayRelativeToIt) {
  std::filesystem::create_directories(folder_.Path("base/models"));
  std::filesystem::create_directories(folder_.Path("variants"));
  folder_.Write("base/models/t.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  folder_.Write("base/base.json",
                R"({"name": "base", "objects": [{"id": "a", "file": "models/t.obj"}]})");
  const std::string variant =
      folder_.Write("variants/v.json", R"({"extends": "../base/base.json", "name": "variant"})");
  const Catalog catalog = LoadCatalog(variant);
  EXPECT_EQ(catalog.name, "variant");
  EXPECT_EQ(catalog.objects.at(0).source, folder_.Path("base/models/t.obj"));
}

TEST(ManifestDocsTest, EveryKeyIsDocumentedInTheDatasetsReadme) {
  const std::string readme = ReadAll(std::string(EVALRUN_SOURCE_DIR) + "/datasets/README.md");
  ASSERT_FALSE(readme.empty());
  const std::vector<FieldDoc> docs = DocumentOptions<ManifestOptions>();
  EXPECT_GT(docs.size(), 15u);
  for (const auto& doc : docs) {
    std::string key = doc.key;
    const size_t last = key.find_last_of(".]");
    if (last != std::string::npos) key = key.substr(key[last] == ']' ? last + 2 : last + 1);
    EXPECT_NE(readme.find("`" + key + "`"), std::string::npos) << doc.key << " not in README";
  }
}

}  // namespace
}  // namespace evalrun
