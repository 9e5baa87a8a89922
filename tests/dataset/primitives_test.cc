#include "dataset/primitives.h"

#include <cmath>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "dataset/mesh_ops.h"
#include "geometry/symmetry.h"
#include "mesh_checks.h"

namespace evalrun {
namespace {

using testing::GeometricNormal;
using testing::PointSet;
using testing::TriangleCentroid;
using testing::UnpairedEdges;

constexpr double kChordError = 5e-5;  // the manifest default

struct PrimitiveCase {
  std::string name;
  std::function<Mesh()> make;
  Eigen::Vector3d extent;
  double volume;  // analytic
  // Outward direction at a surface point, for the winding check (convex: from the centre).
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> outward;
  bool flat_faces_only;
};

Eigen::Vector3d FromCentre(const Eigen::Vector3d& p) { return p; }

std::vector<PrimitiveCase> Cases() {
  const double r = 0.01;  // the die's edge radius
  const double inner = 0.08 - 2 * r;
  // Rounded box volume: inner box + 6 slabs + 12 quarter cylinders (= 3 full) + 1 sphere.
  const double rounded_volume = std::pow(inner, 3) + 6 * inner * inner * r +
                                3 * M_PI * r * r * inner + 4.0 / 3 * M_PI * r * r * r;
  return {
      {"cube",
       [] {
         return MakeBox({0.08, 0.08, 0.08});
       },
       {0.08, 0.08, 0.08},
       0.08 * 0.08 * 0.08,
       FromCentre,
       true},
      {"plane",
       [] {
         return MakeBox({0.12, 0.12, 0.005});
       },
       {0.12, 0.12, 0.005},
       0.12 * 0.12 * 0.005,
       FromCentre,
       true},
      {"die",
       [] {
         return MakeRoundedBox({0.08, 0.08, 0.08}, 0.01, kChordError);
       },
       {0.08, 0.08, 0.08},
       rounded_volume,
       FromCentre,
       false},
      {"cylinder",
       [] { return MakeCylinder(0.04, 0.12, kChordError); },
       {0.08, 0.08, 0.12},
       M_PI * 0.04 * 0.04 * 0.12,
       FromCentre,
       false},
      {"cone",
       [] { return MakeCone(0.05, 0.10, kChordError); },
       {0.10, 0.10, 0.10},
       M_PI * 0.05 * 0.05 * 0.10 / 3,
       FromCentre,
       false},
      {"sphere",
       [] { return MakeSphere(0.05, kChordError); },
       {0.10, 0.10, 0.10},
       4.0 / 3 * M_PI * std::pow(0.05, 3),
       FromCentre,
       false},
      {"torus",
       [] { return MakeTorus(0.05, 0.02, kChordError); },
       {0.14, 0.14, 0.04},
       2 * M_PI * M_PI * 0.05 * 0.02 * 0.02,
       // From the nearest point of the tube's centre circle.
       [](const Eigen::Vector3d& p) {
         const Eigen::Vector3d ring = 0.05 * Eigen::Vector3d(p.x(), p.y(), 0).normalized();
         return Eigen::Vector3d(p - ring);
       },
       false},
  };
}

class PrimitiveTest : public ::testing::TestWithParam<PrimitiveCase> {};

TEST_P(PrimitiveTest, BoundingBoxIsTheSpecifiedSizeCentredAtTheOrigin) {
  const PrimitiveCase& c = GetParam();
  const Mesh mesh = c.make();
  const Eigen::AlignedBox3f box = mesh.Bounds();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(box.sizes()[i], c.extent[i], 1e-6) << c.name << " axis " << i;
    EXPECT_NEAR(box.center()[i], 0, 1e-7) << c.name << " axis " << i;
  }
}

TEST_P(PrimitiveTest, ClosedAndWoundCounterClockwiseFromOutside) {
  const PrimitiveCase& c = GetParam();
  const Mesh mesh = c.make();
  ASSERT_FALSE(mesh.triangles.empty());
  EXPECT_EQ(UnpairedEdges(mesh), 0u) << c.name;
  // Positive and close to the analytic volume (tessellation only removes a sliver).
  EXPECT_NEAR(SignedVolume(mesh), c.volume, 0.005 * c.volume) << c.name;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d g = GeometricNormal(mesh, t);
    ASSERT_GT(g.norm(), 0) << c.name << ": degenerate triangle";
    ASSERT_GT(g.dot(c.outward(TriangleCentroid(mesh, t))), 0) << c.name << ": inward triangle";
  }
}

TEST_P(PrimitiveTest, VertexNormalsAreUnitAndAgreeWithTheirTriangles) {
  const PrimitiveCase& c = GetParam();
  const Mesh mesh = c.make();
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  for (const auto& n : mesh.normals) ASSERT_NEAR(n.norm(), 1, 1e-5);
  double worst = 1;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d g = GeometricNormal(mesh, t).normalized();
    for (int k = 0; k < 3; ++k) worst = std::min(worst, g.dot(mesh.normals[t[k]].cast<double>()));
  }
  // Flat faces carry their exact face normal; curved ones deviate by under half a step.
  EXPECT_GT(worst, c.flat_faces_only ? 1 - 1e-6 : 0.99) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Shapes, PrimitiveTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<PrimitiveCase>& param) {
                           return param.param.name;
                         });

TEST(SphereTest, TrianglesStayWithinTheChordErrorOfTheSphere) {
  const double radius = 0.05;
  const Mesh mesh = MakeSphere(radius, kChordError);
  for (const auto& p : mesh.positions) ASSERT_NEAR(p.norm(), radius, 1e-7);
  // The point of a triangle nearest the centre is at least as far as the triangle's plane, so
  // radius minus the plane distance bounds the radial error over the whole triangle.
  double max_error = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = GeometricNormal(mesh, t).normalized();
    const double plane_distance = n.dot(mesh.positions[t[0]].cast<double>());
    max_error = std::max(max_error, radius - plane_distance);
  }
  EXPECT_LE(max_error, kChordError * 1.05);
  EXPECT_LT(max_error, 1e-4);  // what the renderer's back-projection test relies on
  RecordProperty("max_radial_error_mm", std::to_string(max_error * 1000));
  RecordProperty("triangles", std::to_string(mesh.triangle_count()));
}

TEST(SphereTest, ChordErrorFollowsTheOption) {
  const Mesh coarse = MakeSphere(0.05, 1e-3);
  const Mesh fine = MakeSphere(0.05, 1e-5);
  EXPECT_LT(coarse.triangle_count(), fine.triangle_count());
  double max_error = 0;
  for (const auto& t : coarse.triangles) {
    const Eigen::Vector3d n = GeometricNormal(coarse, t).normalized();
    max_error = std::max(max_error, 0.05 - n.dot(coarse.positions[t[0]].cast<double>()));
  }
  EXPECT_LE(max_error, 1e-3 * 1.05);
}

TEST(CurvedSurfaceTest, CylinderAndTorusStayOnTheirSurfaces) {
  const Mesh cylinder = MakeCylinder(0.04, 0.12, kChordError);
  for (const auto& t : cylinder.triangles) {
    // Side triangles: the chord midpoint is the farthest in from the curved wall.
    const Eigen::Vector3d m = TriangleCentroid(cylinder, t);
    if (std::abs(GeometricNormal(cylinder, t).normalized().z()) > 0.5) continue;  // caps
    const Eigen::Vector2d a = cylinder.positions[t[0]].head<2>().cast<double>();
    const Eigen::Vector2d b = cylinder.positions[t[1]].head<2>().cast<double>();
    const Eigen::Vector2d c = cylinder.positions[t[2]].head<2>().cast<double>();
    for (const Eigen::Vector2d& mid :
         {Eigen::Vector2d((a + b) / 2), Eigen::Vector2d((b + c) / 2), Eigen::Vector2d((a + c) / 2)})
      ASSERT_LE(0.04 - mid.norm(), kChordError * 1.01);
    ASSERT_LE(std::abs(m.z()), 0.06);
  }
  const Mesh torus = MakeTorus(0.05, 0.02, kChordError);
  for (const auto& p : torus.positions) {
    const Eigen::Vector3d q = p.cast<double>();
    const double tube = std::hypot(std::hypot(q.x(), q.y()) - 0.05, q.z());
    ASSERT_NEAR(tube, 0.02, 1e-6);
  }
}

TEST(CreaseTest, FlatFacesMeetAtDuplicatedVertices) {
  // A cube has 8 corners but 24 vertices: each face has its own, with its own normal.
  const Mesh cube = MakeBox({0.08, 0.08, 0.08});
  EXPECT_EQ(cube.vertex_count(), 24u);
  EXPECT_EQ(cube.triangle_count(), 12u);
  // The cylinder's rim: side and cap vertices share positions, not normals.
  const Mesh cylinder = MakeCylinder(0.04, 0.12, kChordError);
  size_t rim_vertices = 0, side_normals = 0;
  for (size_t i = 0; i < cylinder.positions.size(); ++i) {
    if (std::abs(std::abs(cylinder.positions[i].z()) - 0.06f) > 1e-7f) continue;
    if (cylinder.positions[i].head<2>().norm() < 0.039f) continue;
    ++rim_vertices;
    if (std::abs(cylinder.normals[i].z()) < 1e-6f) ++side_normals;
  }
  EXPECT_GT(side_normals, 0u);
  EXPECT_EQ(rim_vertices, 2 * side_normals);
}

// The symmetries primitives49.json declares must map each generated mesh onto itself.
void ExpectInvariant(const Mesh& mesh, const std::vector<Eigen::Matrix3d>& rotations,
                     const std::string& name) {
  const PointSet vertices(mesh.positions, 1e-6);
  for (const auto& r : rotations) {
    size_t missing = 0;
    for (const auto& p : mesh.positions)
      if (!vertices.Contains((r * p.cast<double>()).cast<float>())) ++missing;
    EXPECT_EQ(missing, 0u) << name << " under rotation\n" << r;
  }
}

TEST(SymmetryTest, DeclaredRotationsMapEachPrimitiveOntoItself) {
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();  // half turn about x
  ExpectInvariant(MakeBox({0.08, 0.08, 0.08}), Symmetry::Cube().rotations, "cube");
  ExpectInvariant(MakeRoundedBox({0.08, 0.08, 0.08}, 0.01, kChordError), Symmetry::Cube().rotations,
                  "die");
  ExpectInvariant(MakeBox({0.12, 0.12, 0.005}),
                  Symmetry::HalfTurnsAbout({Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitZ()})
                      .rotations,
                  "plane");
  ExpectInvariant(MakeCylinder(0.04, 0.12, kChordError), {flip}, "cylinder");
  ExpectInvariant(MakeTorus(0.05, 0.02, kChordError), {flip}, "torus");
  // The sphere's tessellation is invariant under quarter turns about z and the flip.
  ExpectInvariant(MakeSphere(0.05, kChordError),
                  {flip, Symmetry::NFold(Eigen::Vector3d::UnitZ(), 4).rotations[0]}, "sphere");
}

TEST(ArcSegmentsTest, RoundsUpToMultiplesAndRespectsTheSagitta) {
  const int n = ArcSegments(0.05, 2 * M_PI, 5e-5, 4);
  EXPECT_EQ(n % 4, 0);
  EXPECT_LE(0.05 * (1 - std::cos(M_PI / n)), 5e-5);
  EXPECT_GE(ArcSegments(1.0, 2 * M_PI, 10.0), 3);
}

}  // namespace
}  // namespace evalrun
