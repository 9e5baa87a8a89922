// Whole-object observations (ViewSetOptions sampler "surface") and the classifier path of the
// runner (matcher.classifier lsm/svm, per-descriptor matcher overrides).

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "dataset/catalog.h"
#include "dataset/primitives.h"
#include "match/classifier.h"
#include "runner/experiment.h"
#include "runner/run.h"
#include "runner/surface.h"
#include "runner/training.h"
#include "util/error.h"

namespace evalrun {
namespace {

namespace fs = std::filesystem;

constexpr double kHalf[3] = {0.05, 0.03, 0.02};  // the test box's half extents, metres

ObjectModel Box() {
  ObjectModel object;
  object.id = "box";
  object.mesh = MakeBox(Eigen::Vector3d(2 * kHalf[0], 2 * kHalf[1], 2 * kHalf[2]));
  object.mesh.base_color = {10, 20, 30};
  return object;
}

ViewSetOptions Surface(int points, double noise_mm = 0, bool rotate = false) {
  ViewSetOptions options;
  options.sampler = ViewSetOptions::Sampler::kSurface;
  options.count = 3;
  options.surface_points = points;
  options.surface_noise_mm = noise_mm;
  options.random_rotation = rotate;
  options.distance = 0.7;
  return options;
}

// How far a model-frame point is from the box's surface (0 on it).
double OffSurface(const Eigen::Vector3d& x) {
  double outside = 0, inside = 1e9;
  for (int k = 0; k < 3; ++k) {
    const double d = std::abs(x[k]) - kHalf[k];
    outside = std::max(outside, d);
    inside = std::min(inside, -d);
  }
  return outside > 0 ? outside : inside;
}

Eigen::Vector3d ToModel(const SurfaceView& view, const Eigen::Vector3f& x_cam) {
  return view.cam_from_model.Inverse() * x_cam.cast<double>();
}

TEST(SurfaceViewTest, SamplesTheWholeSurfaceWithBaseColourAndOutwardNormals) {
  const ObjectModel box = Box();
  const SurfaceView view = MakeSurfaceView(box, Surface(4000), 1, "test", 0);
  ASSERT_EQ(view.points.size(), 4000u);
  ASSERT_TRUE(view.points.has_normals());
  ASSERT_EQ(view.points.rgb.size(), 4000u);
  // Without rotation the camera is the view at azimuth 0, elevation 0 and `distance`.
  ViewPoint camera;
  camera.distance = 0.7;
  EXPECT_TRUE(view.cam_from_model.ToMatrix().isApprox(CamFromModelForView(camera).ToMatrix()));
  EXPECT_EQ(view.points.viewpoint, Eigen::Vector3f::Zero());
  int faces[3] = {0, 0, 0};  // points on the +-x, +-y, +-z faces
  for (size_t i = 0; i < view.points.size(); ++i) {
    const Eigen::Vector3d x = ToModel(view, view.points.xyz[i]);
    ASSERT_LT(std::abs(OffSurface(x)), 1e-6) << x.transpose();
    EXPECT_EQ(view.points.rgb[i], (Rgb8{10, 20, 30}));
    const Eigen::Vector3d n =
        view.cam_from_model.rotation.transpose() * view.points.normals[i].cast<double>();
    EXPECT_NEAR(n.norm(), 1, 1e-5);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(x[axis]), kHalf[axis], 1e-6) << "normal not of the point's face";
    EXPECT_GT(n[axis] * x[axis], 0) << "normal points inwards";
    ++faces[axis];
  }
  // Area-weighted: face pairs' areas are 2*(0.06*0.04), 2*(0.1*0.04), 2*(0.1*0.06) of 0.0248.
  const double expected[3] = {0.0048 / 0.0248, 0.008 / 0.0248, 0.012 / 0.0248};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(faces[k] / 4000.0, expected[k], 0.025) << k;
}

TEST(SurfaceViewTest, VertexColoursAndTexturesGiveThePointsColour) {
  // Vertex colours: +x vertices red, -x blue; the +x face is all red, the -x face all blue.
  ObjectModel box = Box();
  for (const auto& p : box.mesh.positions)
    box.mesh.colors.push_back(p.x() > 0 ? Rgb8{255, 0, 0} : Rgb8{0, 0, 255});
  const SurfaceView view = MakeSurfaceView(box, Surface(2000), 3, "train", 0);
  int on_x_faces = 0;
  for (size_t i = 0; i < view.points.size(); ++i) {
    const Eigen::Vector3d x = ToModel(view, view.points.xyz[i]);
    const Rgb8 c = view.points.rgb[i];
    EXPECT_EQ(c[1], 0);
    EXPECT_EQ(c[0] + c[2], 255) << "a blend of the two vertex colours";
    if (std::abs(std::abs(x.x()) - kHalf[0]) < 1e-6) {
      ++on_x_faces;
      EXPECT_EQ(c, x.x() > 0 ? (Rgb8{255, 0, 0}) : (Rgb8{0, 0, 255}));
    } else {
      // The side faces blend linearly in x.
      EXPECT_NEAR(c[0], 255 * (x.x() + kHalf[0]) / (2 * kHalf[0]), 1.01);
    }
  }
  EXPECT_GT(on_x_faces, 100);

  // A texture (2 x 2 texels) on a unit square in z = 0, uv = xy: row 0 of the image is v = 1.
  ObjectModel quad;
  quad.id = "quad";
  quad.mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.mesh.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  quad.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  auto texture = std::make_shared<Texture>();
  texture->width = texture->height = 2;
  texture->rgb = {255, 0, 0, /**/ 0, 255, 0, /**/ 0, 0, 255, /**/ 255, 255, 255};
  quad.mesh.texture = texture;
  quad.mesh.colors.assign(4, Rgb8{1, 2, 3});  // the texture wins, as in the renderer
  const SurfaceView textured = MakeSurfaceView(quad, Surface(500), 3, "train", 0);
  for (size_t i = 0; i < textured.points.size(); ++i) {
    const Eigen::Vector3d x = ToModel(textured, textured.points.xyz[i]);
    const int column = x.x() < 0.5 ? 0 : 1, row = x.y() > 0.5 ? 0 : 1;
    const uint8_t* texel = &texture->rgb[static_cast<size_t>(row * 2 + column) * 3];
    EXPECT_EQ(textured.points.rgb[i], (Rgb8{texel[0], texel[1], texel[2]})) << x.transpose();
  }
}

TEST(SurfaceViewTest, NoiseHasTheRequestedSigmaAndTheSameDrawsAtEveryLevel) {
  const ObjectModel box = Box();
  const SurfaceView clean = MakeSurfaceView(box, Surface(20000), 5, "test", 1);
  const SurfaceView noisy = MakeSurfaceView(box, Surface(20000, 2.0), 5, "test", 1);
  const SurfaceView noisier = MakeSurfaceView(box, Surface(20000, 4.0), 5, "test", 1);
  double sum = 0, sum_sq = 0;
  size_t n = 0;
  for (size_t i = 0; i < clean.points.size(); ++i) {
    const Eigen::Vector3d d = (noisy.points.xyz[i] - clean.points.xyz[i]).cast<double>();
    const Eigen::Vector3d d2 = (noisier.points.xyz[i] - clean.points.xyz[i]).cast<double>();
    for (int k = 0; k < 3; ++k) {
      sum += d[k];
      sum_sq += d[k] * d[k];
      ++n;
      EXPECT_NEAR(d2[k], 2 * d[k], 1e-6) << "the same draws, scaled";
    }
  }
  const double mean = sum / n, sigma = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0, 5e-5);
  EXPECT_NEAR(sigma, 0.002, 0.002 * 0.02);  // 60,000 draws: the estimate is within ~0.6 %
  EXPECT_EQ(noisy.points.rgb, clean.points.rgb);
}

TEST(SurfaceViewTest, RandomRotationIsTheRecordedGroundTruth) {
  const ObjectModel box = Box();
  ViewPoint camera;
  camera.distance = 0.7;
  const Pose unturned = CamFromModelForView(camera);
  std::vector<Eigen::Matrix3d> rotations;
  for (int v = 0; v < 4; ++v) {
    const SurfaceView view = MakeSurfaceView(box, Surface(1000, 0, true), 9, "test", v);
    // The gt pose takes the model's surface onto the points: they lie on the box in its frame.
    for (const auto& x : view.points.xyz) ASSERT_LT(std::abs(OffSurface(ToModel(view, x))), 1e-5);
    // A turn about the centre (the origin): the camera still looks at it from `distance`.
    const Pose turn = unturned.Inverse() * view.cam_from_model;
    EXPECT_LT(turn.translation.norm(), 1e-9);
    EXPECT_NEAR(turn.rotation.determinant(), 1, 1e-9);
    EXPECT_GT(RotationAngle(turn.rotation), 1e-3) << "not rotated";
    for (const auto& r : rotations) EXPECT_GT(RotationAngle(r.transpose() * turn.rotation), 1e-3);
    rotations.push_back(turn.rotation);
    // The row's view point describes that camera.
    EXPECT_TRUE(CamFromModelForView(view.view_point)
                    .ToMatrix()
                    .isApprox(view.cam_from_model.ToMatrix(), 1e-9))
        << view.view_point.azimuth << " " << view.view_point.elevation << " "
        << view.view_point.roll;
    EXPECT_NEAR(view.view_point.distance, 0.7, 1e-9);
  }
}

TEST(SurfaceViewTest, DeterministicPerSeedSetObjectAndViewOnAnyThread) {
  const ObjectModel box = Box();
  const ViewSetOptions options = Surface(3000, 1.5, true);
  auto same = [](const SurfaceView& a, const SurfaceView& b) {
    return a.points.xyz == b.points.xyz && a.points.rgb == b.points.rgb &&
           a.points.normals == b.points.normals &&
           a.cam_from_model.ToMatrix() == b.cam_from_model.ToMatrix();
  };
  const SurfaceView first = MakeSurfaceView(box, options, 4, "test", 2);
  std::vector<SurfaceView> threaded(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] { threaded[t] = MakeSurfaceView(box, options, 4, "test", 2); });
  for (auto& thread : threads) thread.join();
  for (const SurfaceView& view : threaded) EXPECT_TRUE(same(first, view));
  EXPECT_FALSE(same(first, MakeSurfaceView(box, options, 4, "test", 3)));
  EXPECT_FALSE(same(first, MakeSurfaceView(box, options, 4, "train", 2)));
  EXPECT_FALSE(same(first, MakeSurfaceView(box, options, 5, "test", 2)));
}

TEST(SurfaceViewTest, UniformRotationIsARotation) {
  Rng rng(3);
  Eigen::Vector3d mean_axis = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Matrix3d r = UniformRotation(&rng);
    ASSERT_TRUE((r * r.transpose()).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    ASSERT_NEAR(r.determinant(), 1, 1e-12);
    mean_axis += r.col(2);
  }
  EXPECT_LT((mean_axis / 2000).norm(), 0.06);  // images of z spread over the sphere
}

// ---- configs: surface sampler, per-descriptor matcher --------------------------------------

class SurfaceConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              (std::string("evalrun_surface_") +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  std::string Config(const std::string& name, const std::string& body) {
    const fs::path path = folder_ / name;
    std::ofstream(path) << std::string(R"({"name": "surface", "dataset": ")") + EVALRUN_SOURCE_DIR +
                               R"(/datasets/primitives49.json", )" + body + "}";
    return path.string();
  }
  std::string ErrorOf(const std::string& name, const std::string& body) {
    try {
      LoadExperiment(Config(name, body), {});
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path folder_;
};

TEST_F(SurfaceConfigTest, DescriptorMatcherMergesOverTheGlobalOne) {
  const Experiment experiment =
      LoadExperiment(Config("merge.json", R"("matcher": {"k": 3, "lsm": {"object_dims": 2}},
        "descriptors": [
          {"type": "c3hlac", "label": "lsm", "matcher": {"classifier": "lsm",
                                                          "lsm": {"pca_dims": 10}}},
          {"type": "c3hlac", "label": "svm", "matcher": {"classifier": "svm",
                                                          "svm": {"gamma": 0.5}}},
          {"type": "c3hlac", "label": "nn"}])"),
                     {});
  ASSERT_EQ(experiment.descriptors.size(), 3u);
  const MatcherOptions& lsm = experiment.descriptors[0].matcher;
  EXPECT_EQ(lsm.classifier, ClassifierType::kLsm);
  EXPECT_EQ(lsm.lsm.pca_dims, 10);
  EXPECT_EQ(lsm.lsm.object_dims, 2);  // the global block's, kept
  EXPECT_EQ(lsm.k, 3);
  EXPECT_EQ(experiment.descriptors[1].matcher.classifier, ClassifierType::kSvm);
  EXPECT_EQ(experiment.descriptors[1].matcher.svm.gamma, 0.5);
  EXPECT_EQ(experiment.descriptors[1].matcher.svm.c, 128);
  EXPECT_EQ(experiment.descriptors[2].matcher.classifier, ClassifierType::kNearestNeighbour);
  EXPECT_EQ(experiment.descriptors[2].matcher.lsm.object_dims, 2);
  // The override is not a descriptor option: all three train one database.
  EXPECT_EQ(experiment.descriptors[0].options, experiment.descriptors[2].options);
}

TEST_F(SurfaceConfigTest, BadDescriptorMatcherIsAOneLineErrorNamingTheKey) {
  const std::string unknown =
      ErrorOf("a.json", R"("descriptors": [{"type": "c3hlac", "matcher": {"classifier": "knn"}}])");
  EXPECT_NE(unknown.find("a.json: descriptors[0].matcher.classifier: expected one of nn, lsm, svm"),
            std::string::npos)
      << unknown;
  const std::string range = ErrorOf("b.json", R"("descriptors": [{"type": "esf"},
                                 {"type": "c3hlac", "matcher": {"lsm": {"pca_dims": -1}}}])");
  EXPECT_NE(range.find("descriptors[1].matcher.lsm.pca_dims"), std::string::npos) << range;
  const std::string typo =
      ErrorOf("c.json", R"("descriptors": [{"type": "c3hlac", "matcher": {"clasifier": "lsm"}}])");
  EXPECT_NE(typo.find("descriptors[0].matcher.clasifier"), std::string::npos) << typo;
  const std::string not_object =
      ErrorOf("d.json", R"("descriptors": [{"type": "c3hlac", "matcher": "lsm"}])");
  EXPECT_NE(not_object.find("descriptors[0].matcher: expected an object"), std::string::npos)
      << not_object;
  for (const std::string& message : {unknown, range, typo, not_object})
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST_F(SurfaceConfigTest, PerturbationsOfSurfaceTestViewsAreRefusedAtLoad) {
  const std::string message =
      ErrorOf("p.json", R"("test": {"sampler": "surface"}, "perturb": [{"type": "depth_noise"}],
                   "descriptors": [{"type": "c3hlac"}])");
  EXPECT_NE(message.find("p.json: perturb: expected no perturbations with test.sampler "
                         "\"surface\""),
            std::string::npos)
      << message;
  // A swept perturbation inserts one: refused too, naming the sweep condition.
  const std::string swept =
      ErrorOf("q.json", R"("test": {"sampler": "surface"}, "descriptors": [{"type": "c3hlac"}],
                   "sweep": [{"key": "perturb.depth_noise.sigma_mm", "values": [1]}])");
  EXPECT_NE(swept.find("perturb: expected no perturbations"), std::string::npos) << swept;
  // A noise sweep of surface observations is fine.
  EXPECT_NO_THROW(LoadExperiment(
      Config("ok.json", R"("test": {"sampler": "surface"}, "descriptors": [{"type": "c3hlac"}],
                   "sweep": [{"key": "test.surface_noise_mm", "values": [0.5, 1]}])"),
      {}));
}

// A tiny whole-object run: 4 objects, one training example each, rotated noisy test examples.
TEST_F(SurfaceConfigTest, ClassifierRowsRankByTheClassifier) {
  const Experiment experiment = LoadExperiment(Config("run.json", R"("seed": 3,
        "objects": ["cube_red", "cube_green", "sphere_red", "cylinder_blue"],
        "train": {"sampler": "surface", "count": 1, "surface_points": 3000},
        "test": {"sampler": "surface", "count": 2, "surface_points": 3000,
                 "random_rotation": true, "surface_noise_mm": 1},
        "matcher": {"lsm": {"pca_dims": 0, "object_dims": 1}},
        "descriptors": [{"type": "c3hlac", "label": "c3hlac-lsm",
                         "matcher": {"classifier": "lsm"}},
                        {"type": "c3hlac", "label": "c3hlac-svm",
                         "matcher": {"classifier": "svm"}},
                        {"type": "c3hlac", "label": "c3hlac-nn"}],
        "pose": {"refine": {"method": "none"}})"),
                                               {});
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  RunSettings settings;
  settings.progress = false;
  settings.threads = 2;
  const RunResult result = RunExperiment(experiment, catalog, settings);
  ASSERT_EQ(result.rows.size(), 4u * 2 * 3);
  ASSERT_EQ(result.train.size(), 3u);
  EXPECT_EQ(result.train[0].views, 4u);
  EXPECT_GT(result.train[0].classifier_seconds, 0);
  EXPECT_EQ(result.train[2].classifier_seconds, 0);

  // The same classifier trained directly on the same database.
  TrainSettings train_settings;
  train_settings.progress = false;
  const std::vector<TrainedDescriptor> trained =
      TrainDescriptors(experiment, catalog, {&experiment.descriptors[0]}, train_settings);
  ASSERT_EQ(trained.size(), 1u);
  const std::unique_ptr<Classifier> lsm =
      TrainLsm(*trained[0].database, experiment.descriptors[0].matcher.lsm);
  const std::unique_ptr<Classifier> svm =
      TrainSvm(*trained[0].database, experiment.descriptors[1].matcher.svm);
  int checked = 0;
  for (const TrialRow& row : result.rows) {
    ASSERT_EQ(row.status, TrialStatus::kOk) << row.message;
    EXPECT_EQ(row.points, 3000u);
    const size_t object =
        static_cast<size_t>(std::find_if(catalog.objects.begin(), catalog.objects.end(),
                                         [&](const ObjectModel& o) { return o.id == row.object; }) -
                            catalog.objects.begin());
    const SurfaceView view =
        MakeSurfaceView(catalog.objects[object], experiment.options.test, 3, "test", row.view);
    Observation observation;
    observation.points = view.points;
    const Signature signature = trained[0].descriptor->Compute(observation);
    ASSERT_EQ(signature.histograms.size(), 1u);
    if (row.descriptor == "c3hlac-nn") continue;
    const auto ranked =
        (row.descriptor == "c3hlac-lsm" ? *lsm : *svm).Rank(Bins(signature.histograms[0]));
    EXPECT_EQ(row.predicted_object, catalog.objects[static_cast<size_t>(ranked[0].first)].id)
        << row.descriptor;
    EXPECT_FLOAT_EQ(static_cast<float>(row.match_distance), ranked[0].second) << row.descriptor;
    // The rotation is the ground truth: the pose (from the predicted object's only training
    // view, which is unrotated) is off by about the random turn, not NaN.
    if (row.correct) {
      EXPECT_FALSE(std::isnan(row.rot_err_deg));
    }
    ++checked;
  }
  EXPECT_EQ(checked, 16);

  // The same rows for another thread count.
  settings.threads = 1;
  const RunResult again = RunExperiment(experiment, catalog, settings);
  ASSERT_EQ(again.rows.size(), result.rows.size());
  for (size_t i = 0; i < again.rows.size(); ++i) {
    EXPECT_EQ(again.rows[i].predicted_object, result.rows[i].predicted_object);
    EXPECT_EQ(
        std::memcmp(&again.rows[i].match_distance, &result.rows[i].match_distance, sizeof(double)),
        0);
    EXPECT_EQ(again.rows[i].view_roll_deg, result.rows[i].view_roll_deg);
  }
}

}  // namespace
}  // namespace evalrun
