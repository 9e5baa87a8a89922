#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dataset/mesh_ops.h"
#include "dataset/model_files.h"
#include "expect_error.h"
#include "temp_folder.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::FixturePath;
using testing::TempFolder;

Mesh Load(const std::string& path) {
  Hasher content;
  return LoadPly(path, &content);
}

// Appends a value in the requested byte order.
template <typename T>
void Put(T value, bool little_endian, std::string* out) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  const uint16_t probe = 1;
  const bool host_little = *reinterpret_cast<const char*>(&probe) == 1;
  if (host_little != little_endian) std::reverse(bytes, bytes + sizeof(T));
  out->append(bytes, sizeof(T));
}

// A unit square (as one quad) plus one extra triangle, with normals and float colours, an
// extra face property and an extra element carrying a list, so every skip path is used.
std::string BinaryPly(bool little_endian) {
  std::string text =
      std::string("ply\nformat ") + (little_endian ? "binary_little_endian" : "binary_big_endian") +
      " 1.0\ncomment written by ply_loader_test\n"
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property float red\nproperty float green\nproperty float blue\n"
      "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\n"
      "element edge 1\nproperty int vertex1\nproperty list uchar double weights\n"
      "end_header\n";
  const float corners[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; ++i) {
    for (float v : {corners[i][0], corners[i][1], 0.0f, 0.0f, 0.0f, 2.0f})
      Put(v, little_endian, &text);
    for (float c : {1.0f, 0.5f, 0.0f}) Put(c, little_endian, &text);
  }
  Put<uint8_t>(4, little_endian, &text);
  for (int32_t i : {0, 1, 2, 3}) Put(i, little_endian, &text);
  Put<uint8_t>(7, little_endian, &text);
  Put<uint8_t>(3, little_endian, &text);
  for (int32_t i : {0, 2, 3}) Put(i, little_endian, &text);
  Put<uint8_t>(0, little_endian, &text);
  Put<int32_t>(0, little_endian, &text);
  Put<uint8_t>(2, little_endian, &text);
  Put<double>(0.25, little_endian, &text);
  Put<double>(0.75, little_endian, &text);
  return text;
}

TEST(PlyLoaderTest, AsciiWithVertexColoursAndComputedNormals) {
  const Mesh mesh = Load(FixturePath("colored_tetrahedron.ply"));
  ASSERT_EQ(mesh.vertex_count(), 4u);
  EXPECT_EQ(mesh.triangle_count(), 4u);
  ASSERT_EQ(mesh.colors.size(), 4u);
  EXPECT_EQ(mesh.colors[0], (Rgb8{255, 0, 0}));
  EXPECT_EQ(mesh.colors[3], (Rgb8{255, 255, 255}));
  ASSERT_EQ(mesh.normals.size(), 4u);
  // The apex (0,0,1) sees the +z-ward faces: its normal points up and outwards.
  EXPECT_GT(mesh.normals[3].z(), 0);
  EXPECT_NEAR(SignedVolume(mesh), 1.0 / 6, 1e-7);  // wound counter-clockwise from outside
}

TEST(PlyLoaderTest, BinaryLittleAndBigEndianGiveTheSameMesh) {
  TempFolder folder;
  const Mesh little = Load(folder.Write("little.ply", BinaryPly(true)));
  const Mesh big = Load(folder.Write("big.ply", BinaryPly(false)));
  for (const Mesh* mesh : {&little, &big}) {
    ASSERT_EQ(mesh->vertex_count(), 4u);
    ASSERT_EQ(mesh->triangle_count(), 3u);  // the quad fan-triangulated, plus one triangle
    EXPECT_EQ(mesh->triangles[1], Eigen::Vector3i(0, 2, 3));
    EXPECT_EQ(mesh->positions[2], Eigen::Vector3f(1, 1, 0));
    EXPECT_EQ(mesh->normals[0], Eigen::Vector3f::UnitZ());  // normalised from (0, 0, 2)
    EXPECT_EQ(mesh->colors[0], (Rgb8{255, 128, 0}));        // 0..1 floats scaled
  }
}

TEST(PlyLoaderTest, ContentHashFollowsTheBytes) {
  TempFolder folder;
  const std::string path = folder.Write("a.ply", BinaryPly(true));
  Hasher first, second;
  LoadPly(path, &first);
  LoadPly(path, &second);
  EXPECT_EQ(first.Digest(), second.Digest());
  Hasher other;
  LoadPly(folder.Write("b.ply", BinaryPly(false)), &other);
  EXPECT_NE(other.Digest(), first.Digest());
}

TEST(PlyLoaderErrorTest, TruncatedBinaryFile) {
  TempFolder folder;
  const std::string whole = BinaryPly(true);
  const size_t header = whole.find("end_header\n") + 11;
  // Cut inside the faces, then inside the vertices.
  ExpectInputError([&] { Load(folder.Write("cut.ply", whole.substr(0, whole.size() - 30))); },
                   {"cut.ply", "truncated", "face 1 of 2"});
  ExpectInputError([&] { Load(folder.Write("cut2.ply", whole.substr(0, header + 120))); },
                   {"cut2.ply", "truncated", "vertex 3 of 4"});
  // So short that the vertex count alone cannot fit: caught before reading.
  ExpectInputError([&] { Load(folder.Write("cut4.ply", whole.substr(0, header + 40))); },
                   {"cut4.ply", "truncated", "4 vertex elements"});
  ExpectInputError([&] { Load(folder.Write("cut3.ply", whole.substr(0, 60))); },
                   {"cut3.ply", "no end_header"});
  // A header promising far more than the file holds must not allocate for it.
  std::string huge = whole;
  huge.replace(huge.find("element vertex 4"), 16, "element vertex 4000000000");
  ExpectInputError([&] { Load(folder.Write("huge.ply", huge)); }, {"huge.ply", "truncated"});
}

TEST(PlyLoaderErrorTest, BadContent) {
  TempFolder folder;
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const auto expect = [&](const std::string& text, std::initializer_list<std::string> parts) {
    const std::string path = folder.Write("bad.ply", text);
    ExpectInputError([&] { Load(path); }, parts);
  };
  expect(head + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", {"bad.ply", "vertex 1", "non-finite"});
  // A double beyond a float's range: casting it to float would be undefined.
  std::string doubles = head;
  doubles.replace(doubles.find("property float x"), 16, "property double x");
  expect(doubles + "0 0 0\n1e300 0 0\n0 1 0\n3 0 1 2\n",
         {"bad.ply", "vertex 1", "beyond a float's range"});
  expect(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", {"bad.ply", "face 0", "vertex 7", "3 vertices"});
  expect(head + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", {"bad.ply", "face 0", "at least 3"});
  expect(head + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", {"bad.ply", "'zero'"});
  expect(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
      {"bad.ply", "no faces"});
  expect("solid cube\n", {"bad.ply", "not a PLY file"});
  expect("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
         {"bad.ply", "line 4", "property"});
  ExpectInputError([] { Load("/no/such/file.ply"); }, {"/no/such/file.ply", "cannot open"});
}

}  // namespace
}  // namespace evalrun
