// The committed datasets/ycb.json over the YCB scans in ../shared/data/ycb.

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "dataset/catalog.h"
#include "dataset/mesh_ops.h"
#include "temp_folder.h"
#include "util/timer.h"

namespace evalrun {
namespace {

const std::string kYcb = std::string(EVALRUN_SOURCE_DIR) + "/datasets/ycb.json";

class YcbTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Timer timer;
    catalog_ = new Catalog(LoadCatalog(kYcb));
    load_ms_ = timer.ElapsedMs();
  }
  static void TearDownTestSuite() {
    delete catalog_;
    catalog_ = nullptr;
  }
  static const Catalog* catalog_;
  static double load_ms_;
};

const Catalog* YcbTest::catalog_ = nullptr;
double YcbTest::load_ms_ = 0;

TEST_F(YcbTest, AllSixObjectsLoadInMetres) {
  ASSERT_EQ(catalog_->objects.size(), 6u);
  for (const auto& object : catalog_->objects) {
    const Eigen::Vector3f size = object.mesh.Bounds().sizes();
    EXPECT_GT(size.maxCoeff(), 0.05f) << object.id;  // table-top objects: 5 to 30 cm
    EXPECT_LT(size.maxCoeff(), 0.30f) << object.id;
    // Closed scans wound counter-clockwise from outside enclose a positive volume.
    EXPECT_GT(SignedVolume(object.mesh), 0) << object.id;
    EXPECT_EQ(object.mesh.normals.size(), object.mesh.vertex_count());
  }
  std::printf("[ measured ] ycb.json: 6 objects in %.0f ms\n", load_ms_);
  RecordProperty("catalog_load_ms", std::to_string(load_ms_));
}

TEST_F(YcbTest, BananaIsAbout19CentimetresLongAndTextured) {
  const ObjectModel& banana = catalog_->Find("banana");
  EXPECT_NEAR(banana.mesh.Bounds().sizes().maxCoeff(), 0.19f, 0.01f);
  ASSERT_TRUE(banana.mesh.texture);
  EXPECT_EQ(banana.mesh.texture->width, 4096);
  EXPECT_EQ(banana.mesh.texture->height, 4096);
  EXPECT_EQ(banana.mesh.uvs.size(), banana.mesh.vertex_count());
  EXPECT_EQ(banana.symmetry.kind, Symmetry::Kind::kNone);
  // The texture's mean colour is a banana's yellow: red and green well above blue.
  double sum[3] = {0, 0, 0};
  const auto& rgb = banana.mesh.texture->rgb;
  for (size_t i = 0; i < rgb.size(); i += 3)
    for (int c = 0; c < 3; ++c) sum[c] += rgb[i + c];
  EXPECT_GT(sum[0], 1.3 * sum[2]);
  EXPECT_GT(sum[1], 1.3 * sum[2]);
}

TEST_F(YcbTest, GeometryOnlyObjectsGetTheirManifestColour) {
  EXPECT_EQ(catalog_->Find("cracker_box").mesh.base_color, (Rgb8{200, 30, 35}));
  EXPECT_EQ(catalog_->Find("master_chef_can").mesh.base_color, (Rgb8{30, 70, 160}));
  EXPECT_EQ(catalog_->Find("mustard_bottle").mesh.base_color, (Rgb8{250, 205, 20}));
  EXPECT_EQ(catalog_->Find("tomato_soup_can").mesh.base_color, (Rgb8{190, 25, 35}));
  for (const char* id : {"cracker_box", "master_chef_can", "mustard_bottle", "tomato_soup_can"}) {
    EXPECT_FALSE(catalog_->Find(id).mesh.texture) << id;
    EXPECT_TRUE(catalog_->Find(id).mesh.uvs.empty()) << id;  // no texture: vt ignored
  }
  EXPECT_TRUE(catalog_->Find("scissors").mesh.texture);
}

TEST_F(YcbTest, CansTurnAboutTheAxisTheirBoundingBoxShows) {
  for (const char* id : {"master_chef_can", "tomato_soup_can"}) {
    const ObjectModel& can = catalog_->Find(id);
    ASSERT_EQ(can.symmetry.kind, Symmetry::Kind::kContinuous) << id;
    const Eigen::AlignedBox3f box = can.mesh.Bounds();
    const Eigen::Vector3f size = box.sizes();
    // The axis is the odd extent out; the two across it agree (a round cross-section).
    EXPECT_NEAR(size.x(), size.y(), 0.001f) << id;
    EXPECT_GT(size.z(), size.x() * 1.3f) << id;
    EXPECT_TRUE(can.symmetry.axis.isApprox(Eigen::Vector3d::UnitZ())) << id;
    // The axis passes through the bounding-box centre (the files' origin is elsewhere).
    const Eigen::Vector3d centre = box.center().cast<double>();
    EXPECT_LT((can.symmetry.origin - centre).head<2>().norm(), 0.0002) << id;
    EXPECT_GT(centre.head<2>().norm(), 0.005) << id;
  }
  for (const char* id : {"cracker_box", "mustard_bottle", "scissors"})
    EXPECT_EQ(catalog_->Find(id).symmetry.kind, Symmetry::Kind::kNone) << id;
}

TEST(YcbTextureTest, OneDecodePerTextureFileAndLoad) {
  // Two objects over the same banana files share one decoded texture.
  testing::TempFolder folder;
  const std::string banana =
      std::string(EVALRUN_SOURCE_DIR) + "/../shared/data/ycb/banana/textured_simple_reoriented.obj";
  const std::string manifest =
      folder.Write("twice.json", R"({"name": "twice", "objects": [{"id": "a", "file": ")" + banana +
                                     R"("}, {"id": "b", "file": ")" + banana + R"("}]})");
  const Timer timer;
  const Catalog catalog = LoadCatalog(manifest);
  const double ms = timer.ElapsedMs();
  EXPECT_EQ(catalog.objects[0].mesh.texture.get(), catalog.objects[1].mesh.texture.get());
  EXPECT_EQ(catalog.objects[0].content_hash, catalog.objects[1].content_hash);
  const Timer single_timer;
  LoadCatalog(kYcb, {"banana"});
  std::printf("[ measured ] banana alone: %.0f ms; banana twice (one decode): %.0f ms\n",
              single_timer.ElapsedMs(), ms);
}

}  // namespace
}  // namespace evalrun
