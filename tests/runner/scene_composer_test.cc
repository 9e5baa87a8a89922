// Multi-object test scenes: distractor draws, placement geometry, the target-occlusion bound,
// the default (no distractors) being exactly Renderer::Render, and a run with distractors.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "config/check.h"
#include "dataset/catalog.h"
#include "dataset/primitives.h"
#include "geometry/view_sampling.h"
#include "render/renderer.h"
#include "runner/experiment.h"
#include "runner/run.h"
#include "runner/scene_composer.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

constexpr double kDeg = M_PI / 180.0;

ObjectModel Primitive(const std::string& id, Mesh mesh, Rgb8 color) {
  ObjectModel object;
  object.id = id;
  object.mesh = std::move(mesh);
  object.mesh.base_color = color;
  return object;
}

// A packet-sized box (the target), a ball and a can: a small catalog standing on z = -0.035.
std::vector<ObjectModel> MakeObjects() {
  std::vector<ObjectModel> objects;
  objects.push_back(
      Primitive("box", MakeBox(Eigen::Vector3d(0.13, 0.065, 0.07)), Rgb8{200, 60, 30}));
  objects.push_back(Primitive("ball", MakeSphere(0.035, 0.001), Rgb8{230, 200, 40}));
  objects.push_back(Primitive("can", MakeCylinder(0.035, 0.07, 0.001), Rgb8{40, 60, 200}));
  return objects;
}

bool SameView(const RenderedView& a, const RenderedView& b) {
  return a.rgb == b.rgb && a.depth == b.depth && a.mask == b.mask && a.x_begin == b.x_begin &&
         a.x_end == b.x_end && a.y_begin == b.y_begin && a.y_end == b.y_end &&
         a.object_id == b.object_id;
}

size_t DepthPixels(const RenderedView& view) {
  size_t n = 0;
  for (float z : view.depth) n += z > 0;
  return n;
}

class SceneComposerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    objects_ = MakeObjects();
    renderer_ = CreateOsmesaRenderer(Intrinsics{});
  }
  ComposedScene Compose(const TestSceneOptions& options, uint64_t seed, const Pose& cam_from_box,
                        RenderedView* view) {
    Rng rng = MakeRng(seed, {"test-scene", "box", "0"});
    return ComposeTestView(*renderer_, objects_, 0, cam_from_box, Lighting{}, options, rng, view);
  }
  std::vector<ObjectModel> objects_;  // declared first: outlives the renderer that caches it
  std::unique_ptr<Renderer> renderer_;
  const Pose cam_from_box_ = CamFromModelForView({30 * kDeg, 20 * kDeg, 0.7, 0});
};

TEST(TestSceneOptionsTest, ChecksRanges) {
  EXPECT_NO_THROW(TestSceneOptions{}.Check());
  auto expect_error = [](void (*edit)(TestSceneOptions*), const std::string& key) {
    TestSceneOptions options;
    edit(&options);
    try {
      options.Check();
      ADD_FAILURE() << key << ": no error";
    } catch (const OptionError& e) {
      EXPECT_EQ(e.key(), key);
    }
  };
  expect_error([](TestSceneOptions* o) { o->distractors = -1; }, "distractors");
  expect_error([](TestSceneOptions* o) { o->distractors = 255; }, "distractors");
  expect_error([](TestSceneOptions* o) { o->lateral_m = {0.3, 0.1}; }, "lateral_m");
  expect_error([](TestSceneOptions* o) { o->lateral_m = {-0.1, 0.1}; }, "lateral_m");
  expect_error([](TestSceneOptions* o) { o->depth_m = {0.1}; }, "depth_m");
  expect_error([](TestSceneOptions* o) { o->yaw_deg = {0, 1000}; }, "yaw_deg");
  expect_error([](TestSceneOptions* o) { o->gap_m = -0.01; }, "gap_m");
  expect_error([](TestSceneOptions* o) { o->max_target_occlusion = 1.5; }, "max_target_occlusion");
  expect_error([](TestSceneOptions* o) { o->tries = 0; }, "tries");
}

TEST(DrawDistractorsTest, ReproducibleFromTheSeed) {
  TestSceneOptions options;
  options.distractors = 3;
  auto draw = [&](uint64_t seed) {
    Rng rng = MakeRng(seed, {"test-scene", "box", "4"});
    return DrawDistractors(options, 5, 1, rng);
  };
  const std::vector<DistractorDraw> a = draw(7), b = draw(7), c = draw(8);
  ASSERT_EQ(a.size(), 3u);
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].candidates.size(), static_cast<size_t>(options.tries));
    EXPECT_EQ(a[i].object, b[i].object);
    for (size_t k = 0; k < a[i].candidates.size(); ++k) {
      const DistractorDraw::Candidate &x = a[i].candidates[k], &y = b[i].candidates[k];
      EXPECT_EQ(x.lateral_m, y.lateral_m);
      EXPECT_EQ(x.depth_m, y.depth_m);
      EXPECT_EQ(x.yaw_rad, y.yaw_rad);
      EXPECT_GE(std::abs(x.lateral_m), options.lateral_m[0]);
      EXPECT_LE(std::abs(x.lateral_m), options.lateral_m[1]);
      EXPECT_GE(x.depth_m, options.depth_m[0]);
      EXPECT_LE(x.depth_m, options.depth_m[1]);
      differs |= x.depth_m != c[i].candidates[k].depth_m;
    }
  }
  EXPECT_TRUE(differs) << "another seed draws other placements";
}

TEST(DrawDistractorsTest, DistractorsAreOtherObjects) {
  TestSceneOptions options;
  for (size_t target = 0; target < 4; ++target) {
    Rng rng = MakeRng(1, {"test-scene", std::to_string(target)});
    options.distractors = 3;
    const std::vector<DistractorDraw> draws = DrawDistractors(options, 4, target, rng);
    ASSERT_EQ(draws.size(), 3u);
    std::set<size_t> seen;
    for (const DistractorDraw& draw : draws) {
      EXPECT_NE(draw.object, target);
      EXPECT_LT(draw.object, 4u);
      seen.insert(draw.object);
    }
    EXPECT_EQ(seen.size(), 3u) << "each a different object while there are enough";
    options.distractors = 7;  // more than the others: repeated, never the target
    for (const DistractorDraw& draw : DrawDistractors(options, 4, target, rng))
      EXPECT_NE(draw.object, target);
  }
  Rng rng(1);
  EXPECT_TRUE(DrawDistractors(options, 1, 0, rng).empty()) << "the target is the only object";
}

// Seen from the side (elevation 0), depth is the camera's z and lateral its x.
TEST_F(SceneComposerTest, PlacementFollowsTheLineOfSight) {
  const Pose cam_from_box = CamFromModelForView({40 * kDeg, 0, 0.7, 0});
  const DistractorDraw::Candidate candidate{0.2, 0.15, 1.0};
  const Pose box_from_ball = PlaceDistractor(objects_[0], objects_[1], cam_from_box, candidate);
  const Eigen::Vector3d ball = cam_from_box * (box_from_ball * Eigen::Vector3d::Zero());
  const Eigen::Vector3d box = cam_from_box * Eigen::Vector3d::Zero();
  EXPECT_NEAR(ball.z() - box.z(), 0.15, 1e-9);
  EXPECT_NEAR(std::abs(ball.x() - box.x()), 0.2, 1e-9);
  // On the box's support plane: the ball's lowest point at the box's.
  EXPECT_NEAR((box_from_ball * Eigen::Vector3d(0, 0, -0.035)).z(), -0.035, 1e-6);
  EXPECT_NEAR(std::atan2(box_from_ball.rotation(1, 0), box_from_ball.rotation(0, 0)), 1.0, 1e-9);
}

TEST_F(SceneComposerTest, NoDistractorsIsRender) {
  RenderedView alone, composed;
  renderer_->Render(objects_[0], cam_from_box_, Lighting{}, &alone);
  const ComposedScene scene = Compose(TestSceneOptions{}, 1, cam_from_box_, &composed);
  EXPECT_TRUE(SameView(alone, composed));
  EXPECT_TRUE(scene.distractors.empty());
  EXPECT_EQ(scene.target_pixels, alone.CountMaskPixels());
  EXPECT_GT(scene.target_pixels, 0u);
}

TEST_F(SceneComposerTest, PlacementsAreReproducibleAndTheMaskIsTheTargets) {
  TestSceneOptions options;
  options.distractors = 2;
  RenderedView alone, first, second;
  renderer_->Render(objects_[0], cam_from_box_, Lighting{}, &alone);
  const ComposedScene a = Compose(options, 3, cam_from_box_, &first);
  const ComposedScene b = Compose(options, 3, cam_from_box_, &second);
  ASSERT_EQ(a.distractors.size(), 2u);
  ASSERT_EQ(b.distractors.size(), 2u);
  std::set<size_t> placed;
  for (size_t i = 0; i < a.distractors.size(); ++i) {
    EXPECT_EQ(a.distractors[i].object, b.distractors[i].object);
    EXPECT_EQ(a.distractors[i].target_from_model.translation,
              b.distractors[i].target_from_model.translation);
    placed.insert(a.distractors[i].object);
  }
  EXPECT_EQ(placed, (std::set<size_t>{1, 2}));
  EXPECT_TRUE(SameView(first, second));
  // rgb and depth hold the distractors; the mask is the target's visible part.
  EXPECT_GT(DepthPixels(first), DepthPixels(alone) + 200);
  EXPECT_EQ(first.object_id, "box");
  EXPECT_EQ(first.cam_from_model.translation, cam_from_box_.translation);
  size_t outside = 0;
  for (size_t i = 0; i < first.mask.size(); ++i)
    outside += first.mask[i] != 0 && alone.mask[i] == 0;
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(first.CountMaskPixels(), a.target_pixels);
  // A camera farther along the same line (the scale sweep) keeps the placements.
  Pose farther = cam_from_box_;
  farther.translation *= 1.5;
  RenderedView far_view;
  const ComposedScene c = Compose(options, 3, farther, &far_view);
  ASSERT_EQ(c.distractors.size(), 2u);
  for (size_t i = 0; i < c.distractors.size(); ++i)
    EXPECT_LT((c.distractors[i].target_from_model.translation -
               a.distractors[i].target_from_model.translation)
                  .norm(),
              1e-9);
}

// Distractors drawn in front of the box hide much of it: the bound re-draws or drops them.
TEST_F(SceneComposerTest, TargetOcclusionBoundHolds) {
  TestSceneOptions options;
  options.distractors = 2;
  options.lateral_m = {0.0, 0.08};
  options.depth_m = {-0.2, -0.08};
  options.gap_m = 0;
  RenderedView alone;
  renderer_->Render(objects_[0], cam_from_box_, Lighting{}, &alone);
  const double alone_pixels = static_cast<double>(alone.CountMaskPixels());
  int redraws = 0, bounded_placed = 0;
  bool unbounded_hides_more = false;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    options.max_target_occlusion = 1.0;
    RenderedView view;
    const ComposedScene unbounded = Compose(options, seed, cam_from_box_, &view);
    const double unbounded_hidden = 1 - static_cast<double>(view.CountMaskPixels()) / alone_pixels;
    options.max_target_occlusion = 0.15;
    const ComposedScene bounded = Compose(options, seed, cam_from_box_, &view);
    const double hidden = 1 - static_cast<double>(view.CountMaskPixels()) / alone_pixels;
    EXPECT_LE(hidden, 0.15 + 1e-12) << "seed " << seed;
    EXPECT_NEAR(bounded.TargetOcclusion(), hidden, 1e-12);
    unbounded_hides_more |= unbounded_hidden > 0.15;
    redraws += bounded.redraws;
    bounded_placed += static_cast<int>(bounded.distractors.size());
    EXPECT_EQ(bounded.distractors.size() + static_cast<size_t>(bounded.dropped), 2u);
  }
  EXPECT_TRUE(unbounded_hides_more) << "the set-up must hide more than the bound without it";
  EXPECT_GT(redraws, 0);
  EXPECT_GT(bounded_placed, 0) << "some draws fit the bound";
}

// Footprints keep a gap: with a gap as large as the whole lateral range, every draw of an
// object next to the box overlaps and the distractor is dropped.
TEST_F(SceneComposerTest, OverlappingFootprintsAreDrawnAgain) {
  TestSceneOptions options;
  options.distractors = 1;
  options.lateral_m = {0.0, 0.02};
  options.depth_m = {0.0, 0.02};
  options.tries = 4;
  RenderedView alone, view;
  renderer_->Render(objects_[0], cam_from_box_, Lighting{}, &alone);
  const ComposedScene scene = Compose(options, 1, cam_from_box_, &view);
  EXPECT_TRUE(scene.distractors.empty());
  EXPECT_EQ(scene.dropped, 1);
  EXPECT_EQ(scene.redraws, 4);
  EXPECT_TRUE(SameView(alone, view)) << "a dropped distractor leaves the target alone";
}

// A small CCH run (datasets/cch.json's banana and packet) through RunExperiment: the scene is
// part of every test view, and its draws do not depend on the thread count.
class TestSceneRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest -j runs them side by side.
    folder_ = std::filesystem::temp_directory_path() /
              (std::string("evalrun_scene_composer_test_") +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
    config_ = (folder_ / "scene.json").string();
    std::ofstream(config_) << R"({"name": "scene_test", "seed": 3, "dataset": ")"
                           << EVALRUN_SOURCE_DIR << R"(/datasets/cch.json",
      "objects": ["banana", "packet"],
      "train": {"sampler": "grid", "first_elevation_deg": 20, "elevation_count": 1,
                "azimuth_step_deg": 20, "distance": 0.7},
      "test": {"sampler": "random", "count": 3, "azimuth_deg": [0, 360],
               "elevation_deg": [20, 20], "roll_deg": [0, 0], "distance_range": [0.7, 0.7]},
      "test_scene": {"distractors": 1, "lateral_m": [0.1, 0.15], "depth_m": [0.0, 0.1]},
      "perturb": [{"type": "background"}],
      "descriptors": [{"type": "cch", "colors": 16}],
      "pose": {"initial": "yaw_vote", "refine": {"method": "none"}},
      "localisation": {"enabled": true}})";
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // The rows without their times, which differ from run to run.
  std::vector<nlohmann::json> Rows(const std::vector<std::string>& overrides, int threads) {
    const Experiment experiment = LoadExperiment(config_, overrides);
    const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
    RunSettings settings;
    settings.progress = false;
    settings.threads = threads;
    std::vector<nlohmann::json> rows;
    for (const TrialRow& row : RunExperiment(experiment, catalog, settings).rows) {
      nlohmann::json j = row.ToJson();
      for (const char* key :
           {"t_render_ms", "t_preprocess_ms", "t_feature_ms", "t_match_ms", "t_pose_ms"})
        j.erase(key);
      rows.push_back(std::move(j));
    }
    return rows;
  }

  std::filesystem::path folder_;
  std::string config_;
};

TEST_F(TestSceneRunTest, SameRowsForAnyThreadCountAndTheSceneChangesThem) {
  const std::vector<nlohmann::json> one = Rows({}, 1), two = Rows({}, 2);
  ASSERT_EQ(one.size(), 6u);
  EXPECT_EQ(one, two);
  EXPECT_NE(one, Rows({"test_scene.distractors=0"}, 2)) << "the distractors reach the image";
}

TEST_F(TestSceneRunTest, WholeObjectObservationsRefuseDistractors) {
  try {
    LoadExperiment(config_, {"test.sampler=surface", "perturb=[]"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test_scene.distractors"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace evalrun
