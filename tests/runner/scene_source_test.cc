#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dataset/expect_error.h"
#include "dataset/organized_scan.h"
#include "dataset/temp_folder.h"
#include "preprocess/view_io.h"
#include "report/bop.h"
#include "report/bop_export.h"
#include "runner/run.h"
#include "runner/scene_select.h"
#include "runner/scene_source.h"
#include "runner/scoring.h"

namespace evalrun {
namespace {

using testing::ExpectInputError;
using testing::TempFolder;

const std::string kData = std::string(EVALRUN_SOURCE_DIR) + "/../shared/data/pcl/";
const std::string kScene = "milk_cartoon_all_small_clorox.pcd";

// The milk carton's ground truth in the real scene: milk_color.pcd was cut out of this scene,
// so re-centred on its bounding box the model sits at that centre (datasets/real_milk.json).
SceneFileOptions MilkScene() {
  SceneFileOptions scene;
  scene.file = kScene;
  scene.object = "milk";
  scene.cam_from_model = {1, 0, 0, -0.063138, 0, 1, 0, -0.137755, 0, 0, 1, 0.8025, 0, 0, 0, 1};
  return scene;
}

TEST(SceneSourceTest, RealKinectSceneLoadsWithTheKinectPinhole) {
  const LoadedScene scene = LoadScene(MilkScene(), kData);
  EXPECT_EQ(scene.cloud.width, 640);
  EXPECT_EQ(scene.cloud.height, 480);
  EXPECT_TRUE(scene.has_color);
  EXPECT_EQ(scene.cloud.valid_count, 241407u);
  // PCL's Kinect grabber projects with f = 525 and the image centre.
  EXPECT_NEAR(scene.view.intrinsics.fx, 525.0, 0.5);
  EXPECT_NEAR(scene.view.intrinsics.fy, 525.0, 0.5);
  EXPECT_NEAR(scene.view.intrinsics.cx, 319.5, 0.5);
  EXPECT_NEAR(scene.view.intrinsics.cy, 239.5, 0.5);
  // The image the 2-D pipelines see carries the file's colours and depths.
  size_t coloured = 0, with_depth = 0;
  for (size_t i = 0; i < scene.cloud.size(); ++i) {
    coloured += scene.view.rgb[3 * i] + scene.view.rgb[3 * i + 1] + scene.view.rgb[3 * i + 2] > 0;
    with_depth += scene.view.depth[i] > 0;
  }
  EXPECT_GT(coloured, 300000u);
  EXPECT_EQ(with_depth, scene.cloud.valid_count);
}

TEST(SceneSourceTest, FloorRemovedAndTheCartonIsOneCluster) {
  const SceneFileOptions truth = MilkScene();
  const LoadedScene scene = LoadScene(truth, kData);
  SceneSourceOptions options;
  options.max_depth_m = 1.6;
  const SceneClusters clusters = ClusterScene(scene, options);
  EXPECT_TRUE(clusters.plane_found);
  EXPECT_GT(clusters.plane_points, 100000u);
  // The detergent, the carton, the bleach jug and the lid in front.
  ASSERT_GE(clusters.clusters.size(), 4u);
  // The model's own points, posed at the ground truth, fall on one cluster: the carton's.
  std::vector<Eigen::Vector3f> model;
  for (size_t i = 0; i < scene.cloud.size(); i += 7) {
    const Eigen::Vector3f& p = scene.cloud.xyz[i];
    if (std::isfinite(p.z()) && p.x() > -0.14 && p.x() < 0.014 && p.y() > -0.26 && p.y() < -0.02 &&
        p.z() > 0.714 && p.z() < 0.891)
      model.push_back(p - Eigen::Vector3f(-0.063138f, -0.137755f, 0.8025f));
  }
  const int by_pose = TruthCluster(clusters, scene.view.intrinsics, truth, model);
  ASSERT_GE(by_pose, 0);
  const SceneCluster& carton = clusters.clusters[static_cast<size_t>(by_pose)];
  EXPECT_NEAR(carton.pixel_centroid.x(), 280, 25);
  EXPECT_NEAR(carton.pixel_centroid.y(), 150, 30);
  EXPECT_NEAR(carton.centroid.z(), 0.80, 0.08);
  EXPECT_GT(carton.extent_m, 0.15);
  EXPECT_LT(carton.extent_m, 0.40);
  SceneFileOptions by_pixel = truth;
  by_pixel.cam_from_model.clear();
  by_pixel.object_pixel = {280, 150};
  EXPECT_EQ(TruthCluster(clusters, scene.view.intrinsics, by_pixel, {}), by_pose);
  SceneFileOptions unknown = by_pixel;
  unknown.object_pixel.clear();
  EXPECT_EQ(TruthCluster(clusters, scene.view.intrinsics, unknown, model), -1);
}

TEST(SceneSourceTest, DepthPngPairRoundTrips) {
  // A rendered-like view written in evalrun's own view format, read back as a capture.
  RenderedView view;
  view.intrinsics = Intrinsics{};
  const int w = view.intrinsics.width, h = view.intrinsics.height;
  view.rgb.assign(static_cast<size_t>(w) * h * 3, 90);
  view.depth.assign(static_cast<size_t>(w) * h, 0.0f);
  view.mask.assign(static_cast<size_t>(w) * h, 0);
  for (int y = 100; y < 300; ++y)
    for (int x = 200; x < 400; ++x) {
      view.depth[static_cast<size_t>(y) * w + x] = 0.5f + 0.001f * static_cast<float>(x - 200);
      view.rgb[3 * (static_cast<size_t>(y) * w + x)] = 250;
    }
  view.x_begin = 200;
  view.x_end = 400;
  view.y_begin = 100;
  view.y_end = 300;
  TempFolder folder;
  WriteViewFiles(view, Lighting{}, folder.path());
  SceneFileOptions file;
  file.file = folder.path() + "/depth.png";
  file.rgb = folder.path() + "/rgb.png";
  file.pinhole = {525, 525, 319.5, 239.5};
  EXPECT_NO_THROW(file.Check());
  const LoadedScene scene = LoadScene(file, "/");
  EXPECT_EQ(scene.cloud.valid_count, 200u * 200u);
  const size_t probe = static_cast<size_t>(150) * w + 300;
  ASSERT_TRUE(scene.cloud.IsValid(probe));
  EXPECT_NEAR(scene.cloud.xyz[probe].z(), 0.6, 0.0006);  // millimetre steps
  EXPECT_NEAR(scene.cloud.xyz[probe].x(), (300 - 319.5) * 0.6 / 525, 1e-4);
  EXPECT_EQ(scene.cloud.rgb[probe][0], 250);
  EXPECT_EQ(scene.cloud.x_begin, 200);
  EXPECT_EQ(scene.cloud.y_end, 300);
}

TEST(SceneSourceTest, BadScenesSayWhatIsWrong) {
  SceneFileOptions png;
  png.file = "depth.png";
  try {
    png.Check();
    ADD_FAILURE() << "a depth png without pinhole passed";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "pinhole");
  }
  SceneFileOptions model = MilkScene();
  model.file = "milk_color.pcd";  // a model, not a capture
  ExpectInputError([&] { LoadScene(model, kData); }, {"expected an organized scan"});
  SceneFileOptions missing = MilkScene();
  missing.file = "no_such_scene.pcd";
  ExpectInputError([&] { LoadScene(missing, kData); }, {"no_such_scene.pcd"});
  SceneFileOptions pose = MilkScene();
  pose.cam_from_model[0] = 2;  // not a rotation
  try {
    pose.Check();
    ADD_FAILURE() << "a scaled pose passed";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "cam_from_model");
  }
}

TrialRow ClusterRow(const std::string& predicted, double inliers, const std::string& status) {
  TrialRow row;
  row.descriptor = "esf";
  row.object = "milk";
  row.predicted_object = predicted;
  row.correct = predicted == "milk";
  row.rank = row.correct ? 1 : 2;
  row.inlier_fraction = inliers;
  row.status = *ParseStatus(status);
  row.t_feature_ms = 2;
  row.detection = true;
  return row;
}

TEST(SceneSelectTest, TakesTheBestVerifiedRecognitionOfTheObject) {
  TrialRow scene;
  scene.trial = 7;
  scene.object = "milk";
  scene.t_render_ms = 30;
  const std::vector<TrialRow> rows = {ClusterRow("cup", 0.99, "ok"), ClusterRow("milk", 0.7, "ok"),
                                      ClusterRow("milk", 0.9, "ok"),
                                      ClusterRow("milk", 0.95, "rejected")};
  const TrialRow right = SelectSceneRow(rows, "milk", 2, scene);
  EXPECT_EQ(right.cluster, 2);
  EXPECT_TRUE(right.correct);
  EXPECT_FALSE(right.detection);
  EXPECT_EQ(right.trial, 7);
  EXPECT_EQ(right.t_render_ms, 30);
  EXPECT_EQ(right.t_feature_ms, 8);  // every cluster was described
  // The same answer on the wrong cluster is wrong.
  const TrialRow wrong = SelectSceneRow(rows, "milk", 1, scene);
  EXPECT_EQ(wrong.cluster, 2);
  EXPECT_FALSE(wrong.correct);
  EXPECT_NE(wrong.message.find("cluster 1"), std::string::npos);
  // Unknown cluster: any recognition counts.
  EXPECT_TRUE(SelectSceneRow(rows, "milk", -1, scene).correct);
}

TEST(SceneSelectTest, NotFoundRejectedAndUnscored) {
  TrialRow scene;
  scene.object = "milk";
  const TrialRow none = SelectSceneRow({ClusterRow("cup", 0.9, "ok"), ClusterRow("lid", 0.8, "ok")},
                                       "milk", 1, scene);
  EXPECT_EQ(none.status, TrialStatus::kNotFound);
  EXPECT_FALSE(none.correct);
  EXPECT_EQ(none.rank, 2);  // the object's cluster ranked milk second
  EXPECT_NE(none.message.find("1: lid"), std::string::npos);
  const TrialRow rejected = SelectSceneRow(
      {ClusterRow("cup", 0.9, "ok"), ClusterRow("milk", 0.3, "rejected")}, "milk", 1, scene);
  EXPECT_EQ(rejected.status, TrialStatus::kRejected);
  EXPECT_EQ(rejected.Score().failed, true);
  TrialRow no_truth = scene;
  no_truth.object.clear();
  const TrialRow unscored = SelectSceneRow(
      {ClusterRow("cup", 0.6, "ok"), ClusterRow("lid", 0.8, "ok")}, "", -1, no_truth);
  EXPECT_EQ(unscored.status, TrialStatus::kUnscored);
  EXPECT_EQ(unscored.predicted_object, "lid");
  EXPECT_EQ(SelectSceneRow({}, "milk", -1, scene).status, TrialStatus::kNotFound);
}

TEST(SceneSelectTest, AbsenceIsScored) {
  TrialRow scene;
  scene.object = kNoObjectInScene;
  // A verified detection of any object is a false positive.
  const TrialRow false_positive = SelectSceneRow(
      {ClusterRow("cup", 0.6, "ok"), ClusterRow("lid", 0.8, "ok")}, kNoObjectInScene, -1, scene);
  EXPECT_EQ(false_positive.status, TrialStatus::kOk);
  EXPECT_EQ(false_positive.predicted_object, "lid");
  EXPECT_FALSE(false_positive.correct);
  EXPECT_FALSE(false_positive.Score().correct);
  EXPECT_NE(false_positive.message.find("false positive: lid"), std::string::npos);
  // Only withdrawn detections (or no cluster at all): "not here" is right.
  for (const std::vector<TrialRow>& clusters :
       {std::vector<TrialRow>{ClusterRow("cup", 0.3, "rejected")}, std::vector<TrialRow>{}}) {
    const TrialRow right = SelectSceneRow(clusters, kNoObjectInScene, -1, scene);
    EXPECT_EQ(right.status, TrialStatus::kNotFound) << right.message;
    EXPECT_TRUE(right.correct);
    EXPECT_TRUE(right.pose_ok);
    EXPECT_EQ(right.rank, 1);
    EXPECT_TRUE(right.predicted_object.empty());
    const TrialScore score = right.Score();
    EXPECT_TRUE(score.correct && score.pose_ok && !score.failed);
    EXPECT_NE(right.message.find("not here: right"), std::string::npos) << right.message;
  }
  // A failure is still a failure.
  TrialRow failed = ClusterRow("", TrialRow::kNaN, "failed");
  failed.message = "no colour";
  EXPECT_EQ(SelectSceneRow({failed}, kNoObjectInScene, -1, scene).status, TrialStatus::kFailed);
  // The whole-image pipelines' outcomes are scored the same way.
  EXPECT_FALSE(ScoreAbsence(ClusterRow("cup", 0.9, "ok"), true).correct);
  EXPECT_TRUE(ScoreAbsence(ClusterRow("cup", 0.9, "rejected"), false).correct);
}

// Issue 19 defect 13, on PCL's real Kinect scene (a carton, a detergent jug, a bleach jug): told
// to find the blue master_chef_can, which is not there, Scaling Series fitted it to the carton's
// blue label (inlier fraction 1.0, depth support 0.83: where the can is seen it is the carton's
// white face) and said "ok". Its colour coverage (0.15-0.17; correct poses measured 0.30-1.00) now
// rejects that. And a scene without any of the dataset's objects (object "none") scores absence:
// "not here" is right, a detection wrong.
TEST(SceneRunTest, AnAbsentObjectIsNotFoundAndAbsenceIsScored) {
  TempFolder folder;
  const std::string config = folder.path() + "/absent.json";
  const auto write = [&](const std::string& dataset, const std::string& object,
                         const std::string& descriptors) {
    std::ofstream(config) << R"({"name": "absent", "dataset": ")" << EVALRUN_SOURCE_DIR
                          << "/datasets/" << dataset << R"(",
      "train": {"sampler": "fibonacci", "count": 40, "distance": 0.8},
      "scenes": {"max_depth_m": 1.6, "files": [{"file": ")"
                          << kData + kScene << R"(", "object": ")" << object << R"("}]},
      "descriptors": )" << descriptors
                          << R"(,
      "verify": {"inlier_distance_mm": 10, "min_inlier_fraction": 0.5}})";
  };
  const auto run = [&] {
    const Experiment experiment = LoadExperiment(config, {});
    const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
    RunSettings settings;
    settings.threads = 2;
    settings.progress = false;
    std::vector<TrialRow> rows;
    for (TrialRow& row : RunExperiment(experiment, catalog, settings).rows)
      if (!row.detection) rows.push_back(std::move(row));
    return rows;
  };
  write("real_milk.json", "master_chef_can",
        R"([{"type": "scaling_series"},
            {"type": "scaling_series", "label": "ss-nocoverage", "min_colour_coverage": 0}])");
  std::vector<TrialRow> rows = run();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].status, TrialStatus::kRejected) << rows[0].message;
  EXPECT_NE(rows[0].message.find("colour coverage 0.1"), std::string::npos) << rows[0].message;
  EXPECT_FALSE(rows[0].correct);
  // The defect as it was: without the coverage test the can "is" on the carton.
  EXPECT_EQ(rows[1].status, TrialStatus::kOk) << rows[1].message;
  EXPECT_EQ(rows[1].predicted_object, "master_chef_can");
  EXPECT_GT(rows[1].inlier_fraction, 0.95);

  // None of the YCB objects is in the scene: Scaling Series searches every class and finds
  // none; a "none" scene refuses a ground-truth pose.
  write("ycb.json", "none", R"([{"type": "scaling_series"}])");
  rows = run();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].object, "none");
  EXPECT_EQ(rows[0].status, TrialStatus::kNotFound) << rows[0].message;
  EXPECT_TRUE(rows[0].correct) << rows[0].message;
  EXPECT_NE(rows[0].message.find("not here: right"), std::string::npos) << rows[0].message;
  SceneFileOptions posed;
  posed.file = "x.pcd";
  posed.object = kNoObjectInScene;
  posed.cam_from_model = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1};
  EXPECT_THROW(posed.Check(), OptionError);
}

// The real scene end to end through RunExperiment: two pipelines, three scenes (the real
// capture with its exact ground truth, a file that does not exist, and the capture's depth
// alone as a depth PNG without colour, its object named by a pixel).
TEST(SceneRunTest, FindsTheRealCartonAndGoesOnPastBadScenes) {
  TempFolder folder;
  const LoadedScene real = LoadScene(MilkScene(), kData);
  RenderedView depth_only = real.view;
  std::fill(depth_only.rgb.begin(), depth_only.rgb.end(), 0);
  WriteViewFiles(depth_only, Lighting{}, folder.path() + "/depth_only");
  const std::string config = folder.path() + "/scenes.json";
  std::ofstream(config) << R"({"name": "scenes", "dataset": ")" << EVALRUN_SOURCE_DIR
                        << R"(/datasets/real_milk.json",
    "objects": ["milk", "bleach_jug"],
    "train": {"sampler": "fibonacci", "count": 40, "distance": 0.8},
    "scenes": {"max_depth_m": 1.6, "files": [
      {"file": ")" << kData + kScene
                        << R"(", "object": "milk", "cam_from_model":
         [1, 0, 0, -0.063138, 0, 1, 0, -0.137755, 0, 0, 1, 0.8025, 0, 0, 0, 1]},
      {"file": "nope.pcd", "object": "milk"},
      {"file": "depth_only/depth.png", "pinhole": [525, 525, 319.5, 239.5], "object": "milk",
       "object_pixel": [280, 150]}]},
    "descriptors": [{"type": "esf"}, {"type": "vcsh"}],
    "pose": {"roll_starts": 12},
    "metrics": {"truth_distance": true},
    "verify": {"inlier_distance_mm": 10, "min_inlier_fraction": 0.5}})";
  const Experiment experiment = LoadExperiment(config, {});
  const Catalog catalog = LoadCatalog(experiment.dataset_path, experiment.options.objects);
  RunSettings settings;
  settings.threads = 2;
  settings.progress = false;
  const RunResult result = RunExperiment(experiment, catalog, settings);
  std::vector<const TrialRow*> trials, detections;
  for (const TrialRow& row : result.rows) (row.detection ? detections : trials).push_back(&row);
  ASSERT_EQ(trials.size(), 6u);  // 3 scenes x 2 pipelines
  for (const TrialRow* row : trials) EXPECT_EQ(row->object, "milk");
  // The real capture: both find the carton on its cluster, and the pose is the cut-out's own.
  for (int d = 0; d < 2; ++d) {
    const TrialRow& row = *trials[static_cast<size_t>(d)];
    EXPECT_EQ(row.view, 0);
    EXPECT_EQ(row.status, TrialStatus::kOk) << row.descriptor << ": " << row.message;
    EXPECT_TRUE(row.correct) << row.descriptor << ": " << row.message;
    EXPECT_EQ(row.cluster, 0);
    EXPECT_LT(row.rot_err_deg, 2.0) << row.descriptor;
    EXPECT_LT(row.trans_err_mm, 5.0) << row.descriptor;
    EXPECT_GT(row.inlier_fraction, 0.95);
    EXPECT_LT(row.icp_rmse_mm, 3.0);
    EXPECT_EQ(row.est_pose.size(), 12u);
  }
  // The missing file fails its rows and names itself; the run went on to the next scene.
  for (int d = 2; d < 4; ++d) {
    EXPECT_EQ(trials[static_cast<size_t>(d)]->status, TrialStatus::kFailed);
    EXPECT_NE(trials[static_cast<size_t>(d)]->message.find("nope.pcd"), std::string::npos);
  }
  // Depth only: ESF still finds the carton (recognition scored by the pixel, no pose truth),
  // VCSH cannot describe colourless points and says so.
  const TrialRow& esf = *trials[4];
  EXPECT_TRUE(esf.correct) << esf.message;
  EXPECT_TRUE(std::isnan(esf.rot_err_deg));
  const TrialRow& vcsh = *trials[5];
  EXPECT_EQ(vcsh.status, TrialStatus::kFailed);
  EXPECT_NE(vcsh.message.find("needs colour"), std::string::npos) << vcsh.message;
  // Every cluster of both readable scenes has one detection row per pipeline.
  EXPECT_GE(detections.size(), 2u * 2u * 4u);
  for (const TrialRow* row : detections) {
    EXPECT_GE(row->cluster, 0);
    // The true object's nearest view is the best match exactly when the carton was predicted.
    if (row->status == TrialStatus::kFailed) continue;  // described nothing
    ASSERT_FALSE(std::isnan(row->truth_distance)) << row->descriptor << " " << row->status;
    if (row->predicted_object == "milk") {
      EXPECT_EQ(row->truth_distance, row->match_distance);
    } else {
      EXPECT_GE(row->truth_distance, row->match_distance);
    }
  }
}

TEST(BopExportTest, AcceptedEstimatesBecomeBopRows) {
  Experiment experiment;
  experiment.options.name = "real_milk";
  DescriptorEntry esf;
  esf.label = "esf";
  experiment.descriptors.push_back(esf);
  Catalog catalog;
  catalog.objects.resize(3);
  catalog.objects[0].id = "cup";
  catalog.objects[1].id = "milk";
  catalog.objects[2].id = "lid";
  catalog.objects[2].bop_obj_id = 17;
  const Pose pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                  Eigen::Vector3d(0.1, -0.2, 0.8));
  auto row = [&](const std::string& predicted, const std::string& status, int64_t trial) {
    TrialRow r;
    r.trial = trial;
    r.descriptor = "esf";
    r.predicted_object = predicted;
    r.status = *ParseStatus(status);
    r.inlier_fraction = 0.75;
    r.t_feature_ms = 100;
    r.t_pose_ms = 50;
    for (int i = 0; i < 9; ++i) r.est_pose.push_back(pose.rotation(i / 3, i % 3));
    for (int i = 0; i < 3; ++i) r.est_pose.push_back(pose.translation(i));
    return r;
  };
  TrialRow detection = row("cup", "ok", 0);
  detection.detection = true;  // a cluster's answer, not the scene's
  const std::vector<TrialRow> rows = {row("milk", "ok", 3), row("lid", "unscored", 4),
                                      row("cup", "rejected", 5), detection};
  TempFolder folder;
  const std::vector<std::string> files = WriteBopResults(folder.path(), experiment, catalog, rows);
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0], folder.path() + "/bop/evalrun-esf_real_milk-test.csv");
  const std::vector<BopEstimate> estimates = ReadBopCsv(files[0]);
  ASSERT_EQ(estimates.size(), 2u);     // not the rejected row, not the detection
  EXPECT_EQ(estimates[0].obj_id, 2);   // milk: its place in the dataset
  EXPECT_EQ(estimates[1].obj_id, 17);  // lid: the manifest's BOP id
  EXPECT_EQ(estimates[0].im_id, 3);
  EXPECT_NEAR(estimates[0].score, 0.75, 1e-9);
  EXPECT_NEAR(estimates[0].time_s, 0.15, 1e-9);
  EXPECT_NEAR((estimates[0].cam_from_model.translation - pose.translation).norm(), 0, 1e-6);
  EXPECT_NEAR((estimates[0].cam_from_model.rotation - pose.rotation).norm(), 0, 1e-6);
}

}  // namespace
}  // namespace evalrun
