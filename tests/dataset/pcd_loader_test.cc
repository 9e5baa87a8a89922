#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "dataset/model_files.h"
#include "dataset/point_normals.h"
#include "expect_error.h"
#include "temp_folder.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::TempFolder;

const std::string kMilk = std::string(EVALRUN_SOURCE_DIR) + "/../shared/data/pcl/milk_color.pcd";

Mesh Load(const std::string& path) {
  Hasher content;
  return LoadPcd(path, &content);
}

// An ASCII PCD of points (x y z and a packed rgb) with the given sensor origin.
std::string AsciiPcd(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& sensor) {
  std::string text = fmt::format(
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
      "WIDTH {}\nHEIGHT 1\nVIEWPOINT {} {} {} 1 0 0 0\nPOINTS {}\nDATA ascii\n",
      points.size(), sensor.x(), sensor.y(), sensor.z(), points.size());
  for (const auto& p : points)
    text += fmt::format("{} {} {} {}\n", p.x(), p.y(), p.z(), 0xFF2080C0u);
  return text;
}

TEST(PcdLoaderTest, MilkCartonFromThePclTestSet) {
  const Mesh mesh = Load(kMilk);
  EXPECT_TRUE(mesh.is_point_cloud);
  EXPECT_TRUE(mesh.triangles.empty());
  EXPECT_GT(mesh.vertex_count(), 13000u);  // 13,704 points, minus any without depth
  EXPECT_LE(mesh.vertex_count(), 13704u);
  ASSERT_EQ(mesh.colors.size(), mesh.vertex_count());
  ASSERT_EQ(mesh.normals.size(), mesh.vertex_count());
  size_t colourful = 0;
  for (const auto& c : mesh.colors) colourful += (c[0] != c[1] || c[1] != c[2]);
  EXPECT_GT(colourful, mesh.vertex_count() / 2);  // real colours, not grey
  // A single Kinect view with the sensor at the origin: normals face it.
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    ASSERT_NEAR(mesh.normals[i].norm(), 1, 1e-5);
    ASSERT_GE(mesh.normals[i].dot(-mesh.positions[i]), 0);
  }
  // Kinect spacing at about a metre is a few millimetres.
  EXPECT_GT(mesh.splat_radius, 0.0005f);
  EXPECT_LT(mesh.splat_radius, 0.01f);
  const Eigen::Vector3f size = mesh.Bounds().sizes();
  EXPECT_LT(size.maxCoeff(), 0.5f);  // a carton, not a room
  RecordProperty("splat_radius_mm", std::to_string(mesh.splat_radius * 1000));
}

TEST(PcdLoaderTest, PlaneNormalsFaceTheSensorAndColoursUnpack) {
  TempFolder folder;
  std::vector<Eigen::Vector3f> plane;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) plane.emplace_back(0.01f * i, 0.01f * j, 1.0f);
  const Mesh mesh = Load(folder.Write("plane.pcd", AsciiPcd(plane, Eigen::Vector3f::Zero())));
  ASSERT_EQ(mesh.vertex_count(), 400u);
  for (const auto& n : mesh.normals) ASSERT_NEAR(n.z(), -1, 1e-5);
  EXPECT_EQ(mesh.colors[0], (Rgb8{0x20, 0x80, 0xC0}));
  // 4th neighbour on a 1 cm grid is 1 cm away (interior points), so 7.5 mm splats.
  EXPECT_NEAR(mesh.splat_radius, 0.0075f, 1e-4f);
}

TEST(PcdLoaderTest, SensorInsideAMergedModelTurnsNormalsOutwards) {
  TempFolder folder;
  std::vector<Eigen::Vector3f> sphere;
  for (int i = 1; i < 30; ++i)
    for (int j = 0; j < 60; ++j) {
      const double polar = M_PI * i / 30, azimuth = 2 * M_PI * j / 60;
      sphere.emplace_back(0.1 * std::sin(polar) * std::cos(azimuth),
                          0.1 * std::sin(polar) * std::sin(azimuth), 0.1 * std::cos(polar));
    }
  const Mesh mesh = Load(folder.Write("ball.pcd", AsciiPcd(sphere, Eigen::Vector3f::Zero())));
  for (size_t i = 0; i < mesh.vertex_count(); ++i)
    ASSERT_GT(mesh.normals[i].dot(mesh.positions[i].normalized()), 0.95f);
}

TEST(PcdLoaderTest, PointsWithoutDepthAreDropped) {
  TempFolder folder;
  std::string text = AsciiPcd({{0, 0, 1}, {0.01f, 0, 1}, {0, 0.01f, 1}, {0.01f, 0.01f, 1}},
                              Eigen::Vector3f::Zero());
  text.replace(text.find("POINTS 4"), 8, "POINTS 5");
  text.replace(text.find("WIDTH 4"), 7, "WIDTH 5");
  text += "nan nan nan 0\n";
  EXPECT_EQ(Load(folder.Write("holes.pcd", text)).vertex_count(), 4u);
}

TEST(PcdLoaderErrorTest, BrokenFiles) {
  TempFolder folder;
  ExpectInputError([] { Load("/no/such/cloud.pcd"); }, {"/no/such/cloud.pcd", "cannot open"});
  std::ifstream in(kMilk, std::ios::binary);
  const std::string bytes(std::istreambuf_iterator<char>(in), {});
  // binary_compressed, cut in half.
  ExpectInputError([&] { Load(folder.Write("cut.pcd", bytes.substr(0, bytes.size() / 2))); },
                   {"cut.pcd", "truncated"});
  // PCL 1.13 itself crashes on these; the loader checks the header first.
  ExpectInputError([&] { Load(folder.Write("garbage.pcd", "hello\n")); },
                   {"garbage.pcd", "not a PCD file", "found 'hello'"});
  ExpectInputError([&] { Load(folder.Write("nodata.pcd", "VERSION 0.7\n")); },
                   {"nodata.pcd", "no DATA line"});
  ExpectInputError([&] { Load(folder.Write("empty.pcd", "")); }, {"empty.pcd", "not a PCD file"});
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\n"
      "POINTS 10\nDATA binary\n";
  ExpectInputError([&] { Load(folder.Write("short.pcd", header + std::string(100, '\0'))); },
                   {"short.pcd", "truncated", "10 points need 120"});
  std::string flat = header;
  flat.replace(flat.find("FIELDS x y z"), 12, "FIELDS x y w");
  ExpectInputError([&] { Load(folder.Write("flat.pcd", flat + std::string(120, '\0'))); },
                   {"flat.pcd", "expected fields x, y, z", "x y w"});
  std::string mismatch = header;
  mismatch.replace(mismatch.find("SIZE 4 4 4"), 10, "SIZE 4 4");
  ExpectInputError([&] { Load(folder.Write("mismatch.pcd", mismatch + std::string(120, '\0'))); },
                   {"mismatch.pcd", "SIZE, TYPE and COUNT"});
  // Found by tests/fuzz: PCL reads "COUNTb" as COUNT and a repeated key past its arrays.
  std::string prefixed = header;
  prefixed.replace(prefixed.find("COUNT "), 6, "COUNTb ");
  ExpectInputError([&] { Load(folder.Write("prefixed.pcd", prefixed + std::string(120, '\0'))); },
                   {"prefixed.pcd", "line 5", "found 'COUNTb'"});
  const std::string repeated = "VERSION 0.7\nFIELDS x y z rgb\n" + header.substr(12);
  ExpectInputError([&] { Load(folder.Write("repeated.pcd", repeated + std::string(120, '\0'))); },
                   {"repeated.pcd", "line 3", "expected FIELDS once"});
  // Found by tests/fuzz: PCL goes on reading header lines after DATA, so binary data that
  // begins like one ("COLUMNS" is FIELDS to PCL) was parsed as a header and crashed it.
  for (const char* body : {"COLUMNS x y z rgb", "\n\n  SIZE 4 4", "#\nWIDTH 99"}) {
    const std::string data = body + std::string(120, '\0');
    ExpectInputError([&] { Load(folder.Write("header_data.pcd", header + data)); },
                     {"header_data.pcd", "begins with '", "expected the points right after DATA"});
  }
  // The check looks at the first line after DATA only: header words later in the data are data.
  std::string grid;
  for (int i = 0; i < 10; ++i) {
    const float xyz[3] = {0.01f * (i % 4), 0.01f * (i / 4), 1.0f};
    grid.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  EXPECT_EQ(Load(folder.Write("grid.pcd", header + grid + "\nCOLUMNS\n")).vertex_count(), 10u);
  // Found by tests/fuzz: a float64 coordinate beyond a float's range was cast to float (undefined)
  // and its inf poisoned the neighbour grid. Such a point is no measurement.
  {
    std::string wide = header;
    wide.replace(wide.find("SIZE 4 4 4"), 10, "SIZE 8 8 8");
    wide.replace(wide.find("WIDTH 10"), 8, "WIDTH 5");
    wide.replace(wide.find("POINTS 10"), 9, "POINTS 5");
    for (int i = 0; i < 5; ++i) {
      const double xyz[3] = {0.01 * (i % 2), 0.01 * (i / 2), i == 4 ? 1e300 : 1.0};
      wide.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    }
    EXPECT_EQ(Load(folder.Write("wide.pcd", wide)).vertex_count(), 4u);
  }
  std::string points = header;
  points.replace(points.find("POINTS 10"), 9, "POINTS 12");
  ExpectInputError([&] { Load(folder.Write("points.pcd", points + std::string(144, '\0'))); },
                   {"points.pcd", "POINTS 12"});
  ExpectInputError(
      [&] {
        Load(folder.Write("two.pcd", AsciiPcd({{0, 0, 1}, {1, 0, 1}}, Eigen::Vector3f::Zero())));
      },
      {"two.pcd", "at least 3"});
}

TEST(PointNeighbourhoodTest, MatchesBruteForceOnARandomCloud) {
  std::vector<Eigen::Vector3f> points;
  uint32_t state = 12345;
  const auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / float(1 << 24);
  };
  // A noisy tilted plane: PCA normals must come out close to its normal.
  const Eigen::Vector3f normal = Eigen::Vector3f(1, 2, 3).normalized();
  const Eigen::Vector3f u = normal.unitOrthogonal(), v = normal.cross(u);
  for (int i = 0; i < 2000; ++i)
    points.push_back(next() * u + next() * v + 0.001f * (next() - 0.5f) * normal);
  const PointNeighbourhoodStats stats = AnalysePointNeighbourhoods(points, 16);
  size_t aligned = 0;
  for (const auto& n : stats.normals) aligned += std::abs(n.dot(normal)) > 0.98f;
  EXPECT_GT(aligned, points.size() * 95 / 100);
  // The median 4th-neighbour distance against brute force.
  std::vector<double> fourth;
  for (const auto& p : points) {
    std::vector<float> d;
    for (const auto& q : points) d.push_back((p - q).norm());
    std::nth_element(d.begin(), d.begin() + 4, d.end());
    fourth.push_back(d[4]);
  }
  std::nth_element(fourth.begin(), fourth.begin() + fourth.size() / 2, fourth.end());
  EXPECT_NEAR(stats.median_spacing, fourth[fourth.size() / 2], 1e-6);
}

// Found by tests/fuzz: one point far out along one axis made the grid's shells thousands of
// cells deep, and its neighbour search ran for hours; now it looks at every point instead.
TEST(PointNeighbourhoodTest, AFarOutlierIsSearchedByBruteForce) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 50; ++j) points.emplace_back(i * 0.02f, j * 0.02f, 0.0f);
  points.emplace_back(1e4f, 0.5f, 0.0f);  // the cell grid spans 10 km along x
  const PointNeighbourhoodStats stats = AnalysePointNeighbourhoods(points, 16);
  ASSERT_EQ(stats.normals.size(), points.size());
  // The grid points' normals are the plane's; spacing is the grid's 2 cm.
  size_t vertical = 0;
  for (size_t i = 0; i + 1 < points.size(); ++i) vertical += std::abs(stats.normals[i].z()) > 0.99f;
  EXPECT_EQ(vertical, points.size() - 1);
  EXPECT_NEAR(stats.median_spacing, 0.02, 1e-5);
}

}  // namespace
}  // namespace evalrun
