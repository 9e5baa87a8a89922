#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "dataset/mesh_ops.h"
#include "dataset/model_files.h"
#include "expect_error.h"
#include "mesh_checks.h"
#include "temp_folder.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::FixturePath;
using testing::GeometricNormal;
using testing::TempFolder;

Mesh Load(const std::string& path, TextureCache* textures = nullptr) {
  TextureCache local;
  Hasher content;
  return LoadObj(path, textures ? textures : &local, &content);
}

TEST(ObjLoaderTest, TexturedQuadWithMaterialLibrary) {
  const Mesh mesh = Load(FixturePath("textured_quad.obj"));
  EXPECT_EQ(mesh.vertex_count(), 4u);    // shared per unique v/vt/vn triple
  ASSERT_EQ(mesh.triangle_count(), 2u);  // the quad, fan-triangulated
  ASSERT_EQ(mesh.uvs.size(), 4u);
  EXPECT_EQ(mesh.uvs[2], Eigen::Vector2f(1, 1));
  for (const auto& n : mesh.normals) EXPECT_EQ(n, Eigen::Vector3f::UnitZ());
  for (const auto& t : mesh.triangles) EXPECT_GT(GeometricNormal(mesh, t).z(), 0);
  ASSERT_TRUE(mesh.texture);
  EXPECT_EQ(mesh.texture->width, 2);
  EXPECT_EQ(mesh.texture->height, 2);
  // Row 0 is the file's top row, in RGB order: red, green / blue, white.
  const std::vector<uint8_t> expected = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  EXPECT_EQ(mesh.texture->rgb, expected);
  // The texture is the colour; Kd 0.5 would darken it.
  EXPECT_EQ(mesh.base_color, (Rgb8{255, 255, 255}));
  EXPECT_TRUE(mesh.colors.empty());
}

TEST(ObjLoaderTest, TextureIsDecodedOncePerCache) {
  TextureCache textures;
  const Mesh a = Load(FixturePath("textured_quad.obj"), &textures);
  const Mesh b = Load(FixturePath("textured_quad.obj"), &textures);
  EXPECT_EQ(a.texture.get(), b.texture.get());
  EXPECT_EQ(textures.size(), 1u);
}

TEST(ObjLoaderTest, AllCornerFormsNegativeIndicesAndPolygons) {
  TempFolder folder;
  const std::string path = folder.Write("forms.obj", R"(# corner forms
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 1.5 0
vt 0 0
vn 0 0 1
o pentagon
g part
s off
f 1 2 3 5 4
f -5//1 -4//1 -3//1
f 1/1 2/1 3/1
)");
  const Mesh mesh = Load(path);
  // Pentagon: 3 triangles; two more faces of one triangle each.
  EXPECT_EQ(mesh.triangle_count(), 5u);
  // Without a texture, vt does not split vertices; v and v//vn do: 5 + 3 vertices.
  EXPECT_EQ(mesh.vertex_count(), 8u);
  EXPECT_TRUE(mesh.uvs.empty());
  for (const auto& n : mesh.normals) EXPECT_NEAR(n.z(), 1, 1e-6);
  // Negative indices are relative to the vertices defined so far: -5 is vertex 1.
  EXPECT_EQ(mesh.positions[mesh.triangles[3][0]], Eigen::Vector3f(0, 0, 0));
}

TEST(ObjLoaderTest, MissingNormalsAreAreaWeightedPerPosition) {
  TempFolder folder;
  // Vertex 1 is shared by a big triangle facing +z (area 2) and a small one facing -x (area
  // 0.125), so its normal leans towards +z in that ratio.
  const std::string path = folder.Write("weights.obj", R"(v 0 0 0
v 2 0 0
v 0 2 0
v 0 0.5 0
v 0 0 -0.5
f 1 2 3
f 1 4 5
)");
  const Mesh mesh = Load(path);
  ASSERT_EQ(mesh.vertex_count(), 5u);
  const Eigen::Vector3f expected = Eigen::Vector3f(-0.125f, 0, 2).normalized();
  EXPECT_NEAR((mesh.normals[0] - expected).norm(), 0, 1e-6) << mesh.normals[0].transpose();
  EXPECT_NEAR(mesh.normals[1].z(), 1, 1e-6);
}

TEST(ObjLoaderTest, TextureSeamSplitsVerticesButNotTheirNormal) {
  TempFolder folder;
  folder.Write("seam.mtl", "newmtl m\nmap_Kd checker.png\n");
  std::ifstream png(FixturePath("checker_2x2.png"), std::ios::binary);
  folder.Write("checker.png", std::string(std::istreambuf_iterator<char>(png), {}));
  // Two triangles share the edge 1-2 but use different texture coordinates on it.
  const std::string path = folder.Write("seam.obj", R"(mtllib seam.mtl
usemtl m
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
vt 0 0
vt 1 0
vt 0 1
vt 0.5 0.5
f 1/1 3/3 2/2
f 1/4 2/4 4/4
)");
  const Mesh mesh = Load(path);
  EXPECT_EQ(mesh.vertex_count(), 6u);
  // Both copies of vertex 1 get the normal of all faces around the position.
  std::vector<Eigen::Vector3f> at_origin;
  for (size_t i = 0; i < mesh.vertex_count(); ++i)
    if (mesh.positions[i].isZero()) at_origin.push_back(mesh.normals[i]);
  ASSERT_EQ(at_origin.size(), 2u);
  EXPECT_EQ(at_origin[0], at_origin[1]);
  EXPECT_NEAR(at_origin[0].y(), -std::sqrt(0.5f), 1e-6);  // the -z and -y faces, equal areas
}

TEST(ObjLoaderTest, MaterialColoursAndVertexColours) {
  TempFolder folder;
  folder.Write("two.mtl", "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n");
  const std::string two = folder.Write("two.obj", R"(mtllib two.mtl
v 0 0 0
v 1 0 0
v 0 1 0
v 1 1 0
usemtl red
f 1 2 3
usemtl blue
f 2 4 3
)");
  const Mesh mixed = Load(two);
  ASSERT_EQ(mixed.colors.size(), mixed.vertex_count());
  EXPECT_EQ(mixed.vertex_count(), 6u);  // vertices 2 and 3 exist once per material
  EXPECT_EQ(mixed.colors[mixed.triangles[0][0]], (Rgb8{255, 0, 0}));
  EXPECT_EQ(mixed.colors[mixed.triangles[1][0]], (Rgb8{0, 0, 255}));

  const std::string one = folder.Write("one.obj",
                                       "mtllib two.mtl\nusemtl blue\nv 0 0 0\nv 1 0 0\n"
                                       "v 0 1 0\nf 1 2 3\n");
  const Mesh single = Load(one);
  EXPECT_TRUE(single.colors.empty());
  EXPECT_EQ(single.base_color, (Rgb8{0, 0, 255}));

  const std::string painted =
      folder.Write("painted.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
  const Mesh vertex_colored = Load(painted);
  ASSERT_EQ(vertex_colored.colors.size(), 3u);
  EXPECT_EQ(vertex_colored.colors[1], (Rgb8{0, 255, 0}));
}

TEST(ObjLoaderTest, GeometryOnlyMeshNamingAnUndefinedMaterialLoads) {
  // The YCB geometry-only meshes say usemtl without any mtllib.
  TempFolder folder;
  const Mesh mesh =
      Load(folder.Write("plain.obj", "usemtl material_0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_EQ(mesh.base_color, Mesh().base_color);
  EXPECT_FALSE(mesh.texture);
}

TEST(ObjLoaderTest, ContentHashCoversObjMtlAndTexture) {
  TempFolder folder;
  const auto copy = [&](const std::string& name) {
    std::ifstream in(FixturePath(name), std::ios::binary);
    return folder.Write(name, std::string(std::istreambuf_iterator<char>(in), {}));
  };
  const std::string obj = copy("textured_quad.obj");
  copy("textured_quad.mtl");
  const std::string png = copy("checker_2x2.png");
  const auto hash = [&] {
    TextureCache textures;
    Hasher content;
    LoadObj(obj, &textures, &content);
    return content.Digest();
  };
  const uint64_t original = hash();
  EXPECT_EQ(hash(), original);
  folder.Write("textured_quad.mtl", "newmtl checker\nKd 0.4 0.5 0.5\nmap_Kd checker_2x2.png\n");
  const uint64_t new_mtl = hash();
  EXPECT_NE(new_mtl, original);
  // Same image, different bytes (another compression): still a different file.
  std::ifstream in(png, std::ios::binary);
  std::string bytes(std::istreambuf_iterator<char>(in), {});
  bytes += "trailing";  // PNG readers ignore data after IEND
  folder.Write("checker_2x2.png", bytes);
  EXPECT_NE(hash(), new_mtl);
}

TEST(ObjLoaderErrorTest, EachBrokenFileIsAOneLineErrorNamingIt) {
  ExpectInputError([] { Load("/no/such/model.obj"); }, {"/no/such/model.obj", "cannot open"});
  ExpectInputError([] { Load(FixturePath("no_faces.obj")); }, {"no_faces.obj", "no faces"});
  ExpectInputError([] { Load(FixturePath("nan_vertex.obj")); },
                   {"nan_vertex.obj", "line 2", "vertex 2", "non-finite"});
  ExpectInputError([] { Load(FixturePath("index_out_of_range.obj")); },
                   {"index_out_of_range.obj", "line 5", "vertex 9", "defines 3"});
  ExpectInputError([] { Load(FixturePath("missing_texture.obj")); },
                   {"missing_texture.mtl", "line 2", "map_Kd no_such_texture.png", "cannot open"});
}

TEST(ObjLoaderErrorTest, MalformedLines) {
  TempFolder folder;
  const auto expect = [&](const std::string& text, std::initializer_list<std::string> parts) {
    const std::string path = folder.Write("bad.obj", text);
    ExpectInputError([&] { Load(path); }, parts);
  };
  expect("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", {"bad.obj", "line 4", "index 0"});
  expect("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\n", {"line 4", "before the first"});
  expect("v 0 0 zero\n", {"line 1", "expected a number"});
  expect("v 0 0\n", {"line 1", "found 2 values"});
  expect("v 0 0 0\nv 1 0 0\nf 1 2\n", {"line 3", "at least 3"});
  expect("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 inf 1\nf 1//1 2//1 3//1\n", {"line 4", "normal 1"});
  expect("mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
         {"bad.obj", "line 1", "nowhere.mtl"});
  // Found by tests/fuzz: a name longer than a file name may be (ENAMETOOLONG) made the
  // existence test throw std::filesystem_error, which ended the program.
  expect("mtllib " + std::string(300, 'm') + ".mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
         {"bad.obj", "line 1", "mtllib"});
  folder.Write("tex.mtl", "newmtl t\nmap_Kd ../textured_quad.png\n");
  expect("mtllib tex.mtl\nusemtl t\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
         {"line 6", "without texture coordinates"});
  folder.Write("garbage.png", "not an image");
  folder.Write("garbage.mtl", "newmtl g\nmap_Kd garbage.png\n");
  expect("mtllib garbage.mtl\nusemtl g\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n",
         {"garbage.mtl", "garbage.png", "not an image"});
}

}  // namespace
}  // namespace evalrun
