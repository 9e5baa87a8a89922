#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "config/document.h"
#include "config/fields.h"
#include "dataset/primitives.h"
#include "geometry/test_shapes.h"
#include "pose/estimate.h"
#include "pose/multi_start.h"
#include "pose/render_compare.h"
#include "pose/scaling_series.h"
#include "util/error.h"

namespace evalrun {
namespace {

using test::Rot;

const Eigen::Vector3d kBoxExtent(0.10, 0.06, 0.04);

ObjectModel MakeObject(const std::string& id, Mesh mesh) {
  ObjectModel object;
  object.id = id;
  object.source = "generated:" + id;
  object.mesh = std::move(mesh);
  return object;
}

ObjectModel Box() { return MakeObject("box", MakeBox(kBoxExtent)); }
ObjectModel Torus() { return MakeObject("torus", MakeTorus(0.05, 0.02, 0.0002)); }

// A pose that looks at the object from 0.7 m, turned so three faces of the box are visible.
const Pose kTruth(Rot(35, Eigen::Vector3d(1, 0.6, 0.2)), Eigen::Vector3d(0.03, -0.02, 0.7));

// The camera-facing half of a dense surface sample (not the PoseModel's own points), in the
// camera frame: a partial view without self-occlusion, which is exact for the box.
PointSet PartialView(const ObjectModel& object, const Pose& cam_from_model, size_t samples) {
  const PoseModel dense(object, samples, /*seed=*/777);
  PointSet view;
  for (size_t i = 0; i < dense.size(); ++i) {
    const Eigen::Vector3d x = cam_from_model * dense.points()[i].cast<double>();
    const Eigen::Vector3d n = cam_from_model.rotation * dense.normals()[i].cast<double>();
    if (n.dot(x) < 0) view.xyz.push_back(x.cast<float>());
  }
  return view;
}

Pose Perturb(const Pose& pose, double deg, double mm) {
  return Pose(Rot(deg, Eigen::Vector3d(0.3, -1, 0.5)) * pose.rotation,
              pose.translation + Eigen::Vector3d(1, 1, -1).normalized() * mm / 1000);
}

double RotErrDeg(const Pose& a, const Pose& b) {
  return RotationAngleBetween(a.rotation, b.rotation) * 180 / M_PI;
}
double TransErrMm(const Pose& a, const Pose& b) {
  return (a.translation - b.translation).norm() * 1000;
}

// ---------------------------------------------------------------------------- PoseModel

TEST(PoseModelTest, BoxSamplesLieOnFacesWithOutwardUnitNormals) {
  const PoseModel model(Box(), 5000, 1);
  ASSERT_EQ(model.size(), 5000u);
  ASSERT_EQ(model.normals().size(), 5000u);
  EXPECT_EQ(model.index().size(), 5000u);
  const Eigen::Vector3d half = kBoxExtent / 2;
  int on_x = 0;
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d p = model.points()[i].cast<double>();
    const Eigen::Vector3d n = model.normals()[i].cast<double>();
    EXPECT_NEAR(n.norm(), 1.0, 1e-6);
    int face = -1;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LE(std::abs(p[a]), half[a] + 1e-6);
      if (std::abs(std::abs(p[a]) - half[a]) < 1e-6 && std::abs(n[a]) > 0.999) face = a;
    }
    ASSERT_GE(face, 0) << "point " << i << " (" << p.transpose() << ") is on no face";
    EXPECT_GT(n[face] * p[face], 0) << "normal points inward at " << p.transpose();
    if (face == 0) ++on_x;
  }
  // Area weighting: the two x faces are 0.06 * 0.04 of the 2 * (60 + 40 + 24) cm^2.
  const double expected = 24.0 / 124.0;
  EXPECT_NEAR(on_x / 5000.0, expected, 0.02);
}

TEST(PoseModelTest, DeterministicPerSeedAndObject) {
  const ObjectModel box = Box();
  const PoseModel a(box, 1000, 5), b(box, 1000, 5), c(box, 1000, 6);
  EXPECT_EQ(a.points(), b.points());
  EXPECT_EQ(a.normals(), b.normals());
  EXPECT_NE(a.points(), c.points());
  ObjectModel renamed = box;
  renamed.id = "other";
  EXPECT_NE(PoseModel(renamed, 1000, 5).points(), a.points());
}

TEST(PoseModelTest, TorusSamplesOnTheSmoothSurface) {
  const PoseModel model(Torus(), 3000, 2);
  ASSERT_EQ(model.size(), 3000u);
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d p = model.points()[i].cast<double>();
    const Eigen::Vector3d n = model.normals()[i].cast<double>();
    const Eigen::Vector3d centre = 0.05 * Eigen::Vector3d(p.x(), p.y(), 0).normalized();
    EXPECT_NEAR((p - centre).norm(), 0.02, 0.0003);  // within the chord error
    EXPECT_NEAR(n.norm(), 1.0, 1e-6);
    EXPECT_GT(n.dot((p - centre).normalized()), 0.99);  // the analytic normal, outward
  }
}

TEST(PoseModelTest, PointCloudsAreSubsampledEvenly) {
  Mesh cloud;
  cloud.is_point_cloud = true;
  std::mt19937 rng(3);
  cloud.positions = test::RandomBox(1000, Eigen::Vector3d(0.05, 0.05, 0.001), &rng);
  const PoseModel model(MakeObject("cloud", cloud), 100, 0);
  ASSERT_EQ(model.size(), 100u);
  for (size_t i = 0; i < 100; ++i) {
    EXPECT_EQ(model.points()[i], cloud.positions[i * 10]);
    EXPECT_NEAR(model.normals()[i].norm(), 1.0f, 1e-5f);
    EXPECT_GT(std::abs(model.normals()[i].z()), 0.9f);  // a thin slab: normals along z
  }
  EXPECT_EQ(PoseModel(MakeObject("cloud", cloud), 5000, 0).size(), 1000u);
}

// Nearest with any hint is the exact nearest neighbour (ties aside: same distance).
TEST(PoseModelTest, NearestWithHintsIsExact) {
  for (const ObjectModel& object : {Box(), Torus()}) {
    const PoseModel model(object, 3000, 4);
    ASSERT_GT(model.neighbour_radius(), 0);
    std::mt19937 rng(9);
    std::uniform_int_distribution<size_t> pick(0, model.size() - 1);
    std::normal_distribution<double> offset(0, 0.004);
    int settled_near = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      const size_t at = pick(rng);
      const Eigen::Vector3d query =
          model.index().points()[at] + Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
      const double exact = model.index().NearestSquaredDistance(query);
      // Hints: the right point's neighbourhood, a random point, none.
      for (size_t hint : {at, pick(rng), PoseModel::kNoPoint}) {
        size_t nearest = 0;
        const double d = model.Nearest(query, hint, 1.0, &nearest);
        ASSERT_EQ(d, exact) << object.id << " trial " << trial;
        ASSERT_EQ(SquaredDistance(query, model.index().points()[nearest]), exact);
        // Bounded: nothing when the nearest is not strictly within the bound.
        EXPECT_EQ(model.Nearest(query, hint, exact, &nearest),
                  std::numeric_limits<double>::infinity());
        EXPECT_EQ(nearest, PoseModel::kNoPoint);
      }
      settled_near += exact < 1e-6;
    }
    EXPECT_GT(settled_near, 100);
  }
}

TEST(PoseModelTest, EmptyMeshGivesAnEmptyModel) {
  const PoseModel model(MakeObject("empty", Mesh()), 100, 0);
  EXPECT_TRUE(model.empty());
  EXPECT_TRUE(model.index().empty());
}

// ---------------------------------------------------------------------------- initial pose

TEST(InitialPoseTest, CentroidRecoversATranslatedView) {
  TrainingView train;
  train.cam_from_model = kTruth;
  train.centroid_cam = Eigen::Vector3f(0.031f, -0.018f, 0.68f);
  const Eigen::Vector3d shift(-0.12, 0.05, 0.3);
  const Pose moved(kTruth.rotation, kTruth.translation + shift);
  const Pose estimate = CentroidInitialPose(train, train.centroid_cam + shift.cast<float>());
  EXPECT_LT(RotErrDeg(estimate, moved), 1e-9);
  EXPECT_LT(TransErrMm(estimate, moved), 1e-4);  // the centroid is float
}

TEST(InitialPoseTest, FrameAlignmentRecoversARigidMotion) {
  TrainingView train;
  train.cam_from_model = kTruth;
  train.centroid_cam = Eigen::Vector3f::Zero();
  train.frames = {Pose(Rot(10, Eigen::Vector3d::UnitZ()), Eigen::Vector3d(0, 0, 0.6)),
                  Pose(Rot(70, Eigen::Vector3d(1, 2, 0)), Eigen::Vector3d(0.01, 0.02, 0.65))};
  train.frame_valid = {false, true};
  // The object moves by `motion` in the camera frame; its surface frames move with it.
  const Pose motion(Rot(40, Eigen::Vector3d(0.2, 1, -0.4)), Eigen::Vector3d(0.1, -0.05, 0.2));
  const Pose scene_truth = motion * kTruth;
  const Pose scene_frame = motion * train.frames[1];

  const auto estimate = FrameInitialPose(train, 1, scene_frame, true);
  ASSERT_TRUE(estimate.has_value());
  EXPECT_LT(RotErrDeg(*estimate, scene_truth), 1e-6);
  EXPECT_LT(TransErrMm(*estimate, scene_truth), 1e-9);

  EXPECT_FALSE(FrameInitialPose(train, 1, scene_frame, false).has_value());
  EXPECT_FALSE(FrameInitialPose(train, 0, scene_frame, true).has_value());  // invalid in training
  EXPECT_FALSE(FrameInitialPose(train, 2, scene_frame, true).has_value());  // no such frame
  EXPECT_FALSE(FrameInitialPose(train, -1, scene_frame, true).has_value());

  // From a Signature's arrays and the Match's query histogram.
  const std::vector<Pose> scene_frames = {Pose(), scene_frame};
  const auto from_arrays = FrameInitialPose(train, 1, scene_frames, {true, true}, 1);
  ASSERT_TRUE(from_arrays.has_value());
  EXPECT_LT(TransErrMm(*from_arrays, scene_truth), 1e-9);
  EXPECT_TRUE(FrameInitialPose(train, 1, scene_frames, {}, 1).has_value());  // empty: all valid
  EXPECT_FALSE(FrameInitialPose(train, 1, scene_frames, {true, false}, 1).has_value());
  EXPECT_FALSE(FrameInitialPose(train, 1, scene_frames, {true, true}, 5).has_value());

  // kFrame falls back to the centroid without valid frames; kCentroid ignores them.
  const Eigen::Vector3f centroid(0.1f, 0, 0.8f);
  const InitialPose framed =
      EstimateInitialPose(InitialPoseMethod::kFrame, train, 1, centroid, scene_frames, {}, 1);
  EXPECT_TRUE(framed.from_frame);
  EXPECT_LT(TransErrMm(framed.cam_from_model, scene_truth), 1e-9);
  const InitialPose fallback =
      EstimateInitialPose(InitialPoseMethod::kFrame, train, 0, centroid, scene_frames, {}, 1);
  EXPECT_FALSE(fallback.from_frame);
  EXPECT_LT(TransErrMm(fallback.cam_from_model, CentroidInitialPose(train, centroid)), 1e-12);
  EXPECT_FALSE(
      EstimateInitialPose(InitialPoseMethod::kCentroid, train, 1, centroid, scene_frames, {}, 1)
          .from_frame);
}

// ---------------------------------------------------------------------------- refinement

struct RefineCase {
  const char* shape;
  RefineMethod method;
};

class RefineConvergenceTest : public testing::TestWithParam<RefineCase> {};

std::string CaseName(const testing::TestParamInfo<RefineCase>& param_info) {
  return std::string(param_info.param.shape) +
         (param_info.param.method == RefineMethod::kIcp ? "Icp" : "PointToPlane");
}

TEST_P(RefineConvergenceTest, ConvergesFromAPerturbedStart) {
  const bool torus = std::string(GetParam().shape) == "torus";
  const ObjectModel object = torus ? Torus() : Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 6000);
  ASSERT_GT(observed.size(), 1500u);
  RefineOptions options;
  options.method = GetParam().method;
  const Pose initial = Perturb(kTruth, 5, 10);
  const RefineResult result = RefinePose(observed, model, initial, options);
  ASSERT_TRUE(result.ok) << result.message;
  // A torus turned about its axis looks the same: only the axis is observable.
  const double rot_err_deg =
      torus ? std::acos(std::min(
                  1.0, (result.cam_from_model.rotation.col(2)).dot(kTruth.rotation.col(2)))) *
                  180 / M_PI
            : RotErrDeg(result.cam_from_model, kTruth);
  EXPECT_LT(rot_err_deg, 0.5);
  EXPECT_LT(TransErrMm(result.cam_from_model, kTruth), 1.0);
  std::cout << "[ info ] " << CaseName({GetParam(), 0}) << ": " << rot_err_deg << " deg, "
            << TransErrMm(result.cam_from_model, kTruth) << " mm, " << result.iterations
            << " iterations, converged " << result.converged << "\n";
  EXPECT_GE(result.iterations, 1);
  // Point-to-plane converges in a few steps; point-to-point creeps (linear convergence).
  if (GetParam().method == RefineMethod::kPointToPlane) {
    EXPECT_TRUE(result.converged);
  }
  EXPECT_TRUE(result.message.empty()) << result.message;
  EXPECT_LT(result.rmse_mm, 2.0);
  EXPECT_GT(result.correspondences, 900u);
  // The same result on every call and from any thread.
  RefineResult again[2];
  std::thread t0([&] { again[0] = RefinePose(observed, model, initial, options); });
  std::thread t1([&] { again[1] = RefinePose(observed, model, initial, options); });
  t0.join();
  t1.join();
  for (const RefineResult& other : again) {
    EXPECT_EQ(other.cam_from_model.ToMatrix(), result.cam_from_model.ToMatrix());
    EXPECT_EQ(other.iterations, result.iterations);
    EXPECT_EQ(other.rmse_mm, result.rmse_mm);
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, RefineConvergenceTest,
                         testing::Values(RefineCase{"box", RefineMethod::kIcp},
                                         RefineCase{"box", RefineMethod::kPointToPlane},
                                         RefineCase{"torus", RefineMethod::kIcp},
                                         RefineCase{"torus", RefineMethod::kPointToPlane}),
                         CaseName);

TEST(RefineTest, FarOffStartFailsWithAMessage) {
  const ObjectModel object = Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 4000);
  const Pose initial(kTruth.rotation, kTruth.translation + Eigen::Vector3d(0.5, 0, 0));
  for (RefineMethod method : {RefineMethod::kIcp, RefineMethod::kPointToPlane}) {
    RefineOptions options;
    options.method = method;
    const RefineResult result = RefinePose(observed, model, initial, options);
    EXPECT_FALSE(result.ok);
    EXPECT_NE(result.message.find("too few correspondences (0 of 1000 points within 15 mm)"),
              std::string::npos)
        << result.message;
    EXPECT_EQ(result.cam_from_model.ToMatrix(), initial.ToMatrix());
  }
}

TEST(RefineTest, EmptyInputsFailWithAMessage) {
  const PoseModel model(Box(), 1000, 1);
  const RefineResult result = RefinePose(PointSet(), model, kTruth, RefineOptions());
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.message, "ICP: no observed points");
  EXPECT_EQ(result.cam_from_model.ToMatrix(), kTruth.ToMatrix());

  const PoseModel empty(MakeObject("empty", Mesh()), 100, 0);
  const RefineResult no_model =
      RefinePose(PartialView(Box(), kTruth, 1000), empty, kTruth, RefineOptions());
  EXPECT_FALSE(no_model.ok);
  EXPECT_EQ(no_model.message, "ICP: the model has no points");
}

TEST(RefineTest, TimeCapStopsAfterOneStep) {
  const ObjectModel object = Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 4000);
  RefineOptions options;
  options.max_time_ms = 1e-6;
  options.convergence_mm = 0;  // would run all 30 iterations otherwise
  const Pose initial = Perturb(kTruth, 5, 10);
  const RefineResult result = RefinePose(observed, model, initial, options);
  EXPECT_TRUE(result.ok);
  EXPECT_EQ(result.iterations, 1);
  EXPECT_FALSE(result.converged);
  EXPECT_NE(result.message.find("time cap"), std::string::npos) << result.message;
  // One step already helps.
  EXPECT_LT(TransErrMm(result.cam_from_model, kTruth), TransErrMm(initial, kTruth));
}

// The default has no wall-clock cap: max_iterations alone ends the loop, so the result is the
// same however slow the machine (issue 19: a 200 ms default bound under load).
TEST(RefineTest, DefaultHasNoTimeCap) {
  EXPECT_EQ(RefineOptions().max_time_ms, 0);
  const ObjectModel object = Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 4000);
  RefineOptions options;
  options.convergence_mm = 0;
  options.max_iterations = 40;
  const Pose initial = Perturb(kTruth, 5, 10);
  const RefineResult first = RefinePose(observed, model, initial, options);
  EXPECT_TRUE(first.ok);
  EXPECT_EQ(first.iterations, 40);
  EXPECT_EQ(first.message, "");
  // Identical when run again (nothing timed decides anything).
  const RefineResult again = RefinePose(observed, model, initial, options);
  EXPECT_EQ(again.iterations, first.iterations);
  EXPECT_EQ(again.cam_from_model.rotation, first.cam_from_model.rotation);
  EXPECT_EQ(again.cam_from_model.translation, first.cam_from_model.translation);
}

// Several starts: the one whose refinement explains the view best wins, wherever it stands.
TEST(RefineTest, BestOfStartsKeepsTheBestVerifiedFit) {
  const ObjectModel object = Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 4000);
  const Pose near = Perturb(kTruth, 3, 5);
  // 8 cm off: past ICP's 15 mm correspondence gate, it cannot be refined and explains nothing.
  const Pose far(kTruth.rotation, kTruth.translation + Eigen::Vector3d(0.08, 0, 0));
  VerifyOptions fit;
  fit.enabled = true;
  for (const std::vector<Pose>& starts :
       {std::vector<Pose>{far, near}, std::vector<Pose>{near, far}}) {
    const BestRefinement best = RefineBestOf(observed, model, starts, RefineOptions(), fit);
    ASSERT_TRUE(best.refined.ok) << best.refined.message;
    EXPECT_LT(RotErrDeg(best.refined.cam_from_model, kTruth), 1.0);
    EXPECT_GT(best.verification.inlier_fraction, 0.9);
    // The winner's own fit, not the last start's.
    const Verification again = VerifyPose(observed, model, best.refined.cam_from_model, fit);
    EXPECT_EQ(again.inlier_fraction, best.verification.inlier_fraction);
  }
  const BestRefinement none = RefineBestOf(observed, model, {}, RefineOptions(), fit);
  EXPECT_FALSE(none.refined.ok);
}

TEST(RefineTest, NoneKeepsTheInitialPoseAndReportsItsFit) {
  const ObjectModel object = Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 4000);
  RefineOptions options;
  options.method = RefineMethod::kNone;
  const RefineResult result = RefinePose(observed, model, kTruth, options);
  EXPECT_TRUE(result.ok);
  EXPECT_EQ(result.iterations, 0);
  EXPECT_EQ(result.cam_from_model.ToMatrix(), kTruth.ToMatrix());
  EXPECT_EQ(result.correspondences, 1000u);
  EXPECT_LT(result.rmse_mm, 2.0);
}

// ---------------------------------------------------------------------------- verification

TEST(VerifyTest, InlierFractionSeparatesRightAndWrongPoses) {
  const ObjectModel object = Box();
  const PoseModel model(object, 5000, 1);
  const PointSet observed = PartialView(object, kTruth, 4000);
  VerifyOptions options;
  const Verification truth = VerifyPose(observed, model, kTruth, options);
  EXPECT_GT(truth.inlier_fraction, 0.99);
  EXPECT_EQ(truth.points, observed.size());
  EXPECT_TRUE(truth.accepted);
  const Pose shifted(kTruth.rotation, kTruth.translation + Eigen::Vector3d(0.05, 0, 0));
  const Verification wrong = VerifyPose(observed, model, shifted, options);
  EXPECT_LT(wrong.inlier_fraction, 0.3);
  EXPECT_TRUE(wrong.accepted);  // 0: record, never reject

  options.min_inlier_fraction = 0.5;
  EXPECT_FALSE(VerifyPose(observed, model, shifted, options).accepted);
  EXPECT_TRUE(VerifyPose(observed, model, kTruth, options).accepted);

  options.max_points = 100;
  EXPECT_EQ(VerifyPose(observed, model, kTruth, options).points, 100u);
}

TEST(VerifyTest, DisabledOrEmptyRecordsNothing) {
  const PoseModel model(Box(), 1000, 1);
  VerifyOptions options;
  options.enabled = false;
  const Verification off = VerifyPose(PartialView(Box(), kTruth, 1000), model, kTruth, options);
  EXPECT_TRUE(std::isnan(off.inlier_fraction));
  EXPECT_TRUE(off.accepted);
  options.enabled = true;
  options.min_inlier_fraction = 0.2;
  const Verification empty = VerifyPose(PointSet(), model, kTruth, options);
  EXPECT_TRUE(std::isnan(empty.inlier_fraction));
  EXPECT_FALSE(empty.accepted);  // nothing explained cannot pass a threshold
}

// ---------------------------------------------------------------------------- Scaling Series

// The paper's battery (section 4.1): a 20 x 4 x 10 cm box.
ObjectModel Battery() { return MakeObject("battery", MakeBox(Eigen::Vector3d(0.20, 0.04, 0.10))); }

// Rotation error of a box pose, modulo the box's own symmetries (the half turns about its axes).
double BoxRotErrDeg(const Pose& estimate, const Pose& truth) {
  double best = 180;
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1),
                                   Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(-1, -1, 1)}) {
    const Eigen::Matrix3d symmetric = truth.rotation * d.asDiagonal();
    best = std::min(best, RotationAngleBetween(estimate.rotation, symmetric) * 180 / M_PI);
  }
  return best;
}

Eigen::Vector3f Centroid(const PointSet& points) {
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& p : points.xyz) sum += p;
  return sum / static_cast<float>(points.size());
}

TEST(DistanceFieldTest, MatchesTheExactSurfaceDistanceWithinHalfACell) {
  const PoseModel model(Box(), 20000, 3);
  const double cell = 0.004;
  const DistanceField field(model, cell, 0.05, 1);
  EXPECT_NEAR(field.extent().x(), kBoxExtent.x(), 0.002);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.065f, 0.065f);  // inside the grid
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    const double exact = std::sqrt(model.index().NearestSquaredDistance(p.cast<double>()));
    worst = std::max(worst, std::abs(field.Distance(p) - exact));
  }
  EXPECT_LT(worst, cell / 2);
  // Far outside the grid it keeps growing like the distance (continuous, an upper estimate).
  const Eigen::Vector3f far(0.5f, 0.f, 0.f);
  const double exact_far = std::sqrt(model.index().NearestSquaredDistance(far.cast<double>()));
  EXPECT_NEAR(field.Distance(far), exact_far, 0.01);
  EXPECT_GE(field.Distance(far) + 1e-6, exact_far);
  EXPECT_EQ(field.Distance(Eigen::Vector3f(0, std::nanf(""), 0)),
            std::numeric_limits<float>::infinity());
}

TEST(ScalingSeriesTest, ScheduleFollowsThePaper) {
  const PoseModel battery(Battery(), 5000, 1);
  const DistanceField field(battery, 0.004, 0.1, 1);
  const ScalingSeriesSchedule schedule = MakeSchedule(ScalingSeriesOptions{}, field);
  // Half the largest extent (10 cm) down to 3 cm in 16 iterations, as section 4.1.
  ASSERT_EQ(schedule.epsilon.size(), 16u);
  EXPECT_NEAR(schedule.epsilon.back(), 0.03, 1e-9);
  EXPECT_NEAR(schedule.epsilon.front(), 0.1, 0.002);
  EXPECT_TRUE(std::is_sorted(schedule.epsilon.rbegin(), schedule.epsilon.rend()));
  EXPECT_NEAR(schedule.position_radius, 0.5 * std::sqrt(0.2 * 0.2 + 0.04 * 0.04 + 0.1 * 0.1),
              0.003);
}

// Unknown orientation, position from the centroid: the series then ICP land on the truth.
TEST(ScalingSeriesTest, FindsTheBatteryPoseFromTheCentroidAlone) {
  const ObjectModel object = Battery();
  const PoseModel model(object, 5000, 1);
  const DistanceField field(model, 0.004, 0.1, 1);
  int good = 0;
  const int kTrials = 4;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Pose truth(Rot(40.0 + 70 * trial, Eigen::Vector3d(1, 0.3 * trial - 0.4, 0.7)),
                     Eigen::Vector3d(0.05, -0.03, 0.6 + 0.1 * trial));
    const PointSet view = PartialView(object, truth, 8000);
    const ScalingSeriesResult series =
        EstimateScalingSeries(view.xyz, Centroid(view), field, ScalingSeriesOptions{}, 11 + trial);
    ASSERT_TRUE(series.ok);
    EXPECT_GT(series.inlier_fraction, 0.95);
    RefineOptions refine;
    refine.max_correspondence_mm = 40;
    refine.max_iterations = 60;
    const RefineResult refined = RefinePose(view, model, series.cam_from_model, refine);
    const double rot = BoxRotErrDeg(refined.cam_from_model, truth);
    const double trans = TransErrMm(refined.cam_from_model, truth);
    std::cout << "trial " << trial << ": series " << BoxRotErrDeg(series.cam_from_model, truth)
              << " deg " << TransErrMm(series.cam_from_model, truth) << " mm, refined " << rot
              << " deg " << trans << " mm, " << series.evaluations << " evaluations\n";
    good += rot < 1 && trans < 2;
  }
  EXPECT_EQ(good, kTrials);
}

TEST(ScalingSeriesTest, SameSeedSamePose) {
  const ObjectModel object = Battery();
  const PoseModel model(object, 3000, 1);
  const DistanceField field(model, 0.005, 0.1, 1);
  const PointSet view = PartialView(object, kTruth, 4000);
  ScalingSeriesOptions options;
  options.particles = 300;
  const ScalingSeriesResult a = EstimateScalingSeries(view.xyz, Centroid(view), field, options, 7);
  const ScalingSeriesResult b = EstimateScalingSeries(view.xyz, Centroid(view), field, options, 7);
  EXPECT_EQ(a.cam_from_model.ToMatrix(), b.cam_from_model.ToMatrix());
  EXPECT_EQ(a.evaluations, b.evaluations);
  const ScalingSeriesResult c = EstimateScalingSeries(view.xyz, Centroid(view), field, options, 8);
  EXPECT_NE(a.cam_from_model.ToMatrix(), c.cam_from_model.ToMatrix());
}

// Validation (section 3.3): a look-alike of the wrong shape does not reach the inlier fraction
// the right model does, so thresholding rejects it.
TEST(ScalingSeriesTest, ValidationRejectsTheWrongModel) {
  const ObjectModel battery = Battery();
  const ObjectModel torus = Torus();
  const PoseModel battery_model(battery, 5000, 1);
  const DistanceField battery_field(battery_model, 0.004, 0.1, 1);
  const PointSet torus_view = PartialView(torus, kTruth, 6000);
  const PointSet battery_view = PartialView(battery, kTruth, 6000);
  RefineOptions refine;
  refine.max_correspondence_mm = 40;
  VerifyOptions verify;
  verify.min_inlier_fraction = 0.9;
  auto validate = [&](const PointSet& view) {
    const ScalingSeriesResult series =
        EstimateScalingSeries(view.xyz, Centroid(view), battery_field, ScalingSeriesOptions{}, 3);
    const RefineResult refined = RefinePose(view, battery_model, series.cam_from_model, refine);
    return VerifyPose(view, battery_model, refined.cam_from_model, verify);
  };
  const Verification right = validate(battery_view);
  const Verification wrong = validate(torus_view);
  EXPECT_TRUE(right.accepted) << right.inlier_fraction;
  EXPECT_FALSE(wrong.accepted) << wrong.inlier_fraction;
}

TEST(ScalingSeriesTest, ModesAreDistinctAndStartWithTheBest) {
  const ObjectModel object = Battery();
  const PoseModel model(object, 3000, 1);
  const DistanceField field(model, 0.005, 0.1, 1);
  const PointSet view = PartialView(object, kTruth, 4000);
  ScalingSeriesOptions options;
  options.modes = 4;
  const ScalingSeriesResult result =
      EstimateScalingSeries(view.xyz, Centroid(view), field, options, 21);
  ASSERT_GE(result.modes.size(), 1u);
  ASSERT_LE(result.modes.size(), 4u);
  EXPECT_EQ(result.modes.front().ToMatrix(), result.cam_from_model.ToMatrix());
  for (size_t a = 0; a < result.modes.size(); ++a)
    for (size_t b = a + 1; b < result.modes.size(); ++b) {
      const double angle =
          RotationAngleBetween(result.modes[a].rotation, result.modes[b].rotation) * 180 / M_PI;
      // Where each mode puts the model's bounding-box centre (what the particles sample).
      const Eigen::Vector3d centre = field.centre().cast<double>();
      const double apart_mm =
          ((result.modes[a] * centre) - (result.modes[b] * centre)).norm() * 1000;
      EXPECT_TRUE(angle >= 15 - 1e-3 || apart_mm >= 15 - 1e-3)
          << a << " " << b << ": " << angle << " deg, " << apart_mm << " mm";
    }
  options.modes = 1;
  EXPECT_EQ(EstimateScalingSeries(view.xyz, Centroid(view), field, options, 21).modes.size(), 1u);
}

TEST(ScalingSeriesTest, EmptyObservationIsNotOk) {
  const PoseModel model(Box(), 1000, 1);
  const DistanceField field(model, 0.005, 0.05, 1);
  EXPECT_FALSE(EstimateScalingSeries({}, Eigen::Vector3f(0, 0, 1), field, {}, 1).ok);
}

TEST(ScalingSeriesTest, CheckRejectsBadSchedules) {
  ScalingSeriesOptions options;
  options.initial_epsilon_mm = 10;  // below the final 30
  EXPECT_THROW(options.Check(), OptionError);
  options = ScalingSeriesOptions{};
  options.samples_per_particle = options.particles + 1;
  EXPECT_THROW(options.Check(), OptionError);
  EXPECT_NO_THROW(ScalingSeriesOptions{}.Check());
}

// ---------------------------------------------------------------------------- options

template <typename T>
T Read(const std::string& json) {
  Document document;
  document.path = "experiment.json";
  document.root = nlohmann::json::parse(json);
  return ReadOptions<T>(document);
}

template <typename T>
std::string ErrorOf(const std::string& json) {
  try {
    Read<T>(json);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PoseOptionsTest, DefaultsPassAndConfigIsRead) {
  EXPECT_NO_THROW(PoseOptions().Check());
  EXPECT_NO_THROW(VerifyOptions().Check());
  const PoseOptions options = Read<PoseOptions>(
      R"({"initial": "centroid", "refine": {"method": "point_to_plane", "max_iterations": 5}})");
  EXPECT_EQ(options.initial, InitialPoseMethod::kCentroid);
  EXPECT_EQ(options.refine.method, RefineMethod::kPointToPlane);
  EXPECT_EQ(options.refine.max_iterations, 5);
  EXPECT_EQ(options.refine.max_correspondence_mm, 15);
  EXPECT_EQ(Read<RefineOptions>(R"({"method": "none"})").method, RefineMethod::kNone);
  EXPECT_EQ(WriteOptions(PoseOptions())["refine"]["method"], "point_to_plane");
  EXPECT_EQ(WriteOptions(PoseOptions())["initial"], "frame");
  EXPECT_FALSE(DocumentOptions<PoseOptions>("pose").empty());
}

TEST(PoseOptionsTest, CheckRejectsBadValues) {
  auto rejects = [](auto options, const char* key) {
    try {
      options.Check();
    } catch (const OptionError& e) {
      EXPECT_EQ(e.key(), key);
      return;
    }
    ADD_FAILURE() << key << " accepted";
  };
  RefineOptions refine;
  refine.max_correspondence_mm = 0;
  rejects(refine, "max_correspondence_mm");
  refine = RefineOptions();
  refine.max_iterations = 0;
  rejects(refine, "max_iterations");
  refine = RefineOptions();
  refine.max_time_ms = -1;
  rejects(refine, "max_time_ms");
  refine = RefineOptions();
  refine.max_points = 0;
  rejects(refine, "max_points");
  refine = RefineOptions();
  refine.convergence_mm = -0.1;
  rejects(refine, "convergence_mm");
  refine = RefineOptions();
  refine.min_correspondences = 2;
  rejects(refine, "min_correspondences");
  PoseOptions pose;
  pose.refine.max_iterations = -3;
  rejects(pose, "refine.max_iterations");
  pose = PoseOptions();
  pose.model_points = 0;
  rejects(pose, "model_points");
  VerifyOptions verify;
  verify.inlier_distance_mm = 0;
  rejects(verify, "inlier_distance_mm");
  verify = VerifyOptions();
  verify.min_inlier_fraction = 1.5;
  rejects(verify, "min_inlier_fraction");
  verify = VerifyOptions();
  verify.max_points = -1;
  rejects(verify, "max_points");

  EXPECT_NE(
      ErrorOf<PoseOptions>(R"({"refine": {"max_iterations": 0}})").find("refine.max_iterations"),
      std::string::npos);
  EXPECT_NE(ErrorOf<PoseOptions>(R"({"initial": "sgurf"})").find("centroid, frame"),
            std::string::npos);
  EXPECT_NE(ErrorOf<PoseOptions>(R"({"refine": {"metod": "icp"}})").find("metod"),
            std::string::npos);
  EXPECT_NE(ErrorOf<VerifyOptions>(R"({"min_inlier_fraction": 2})").find("min_inlier_fraction"),
            std::string::npos);
}

}  // namespace
}  // namespace evalrun

namespace evalrun {
namespace {

TEST(RollStartsTest, TurnsAboutTheRayThroughTheCentroid) {
  const Pose initial(
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
      Eigen::Vector3d(0.05, -0.1, 0.9));
  const Eigen::Vector3f centroid(0.1f, -0.05f, 0.85f);
  const std::vector<Pose> starts = RollStarts(initial, centroid, 4);
  ASSERT_EQ(starts.size(), 4u);
  EXPECT_NEAR((starts[0].ToMatrix() - initial.ToMatrix()).norm(), 0, 1e-12);
  const Eigen::Vector3d c = centroid.cast<double>();
  const Eigen::Vector3d model_point = initial.Inverse() * c;  // the model point seen at c
  for (size_t k = 0; k < starts.size(); ++k) {
    // The object stays where it was seen ...
    EXPECT_NEAR((starts[k] * model_point - c).norm(), 0, 1e-9);
    // ... turned by k quarter turns about the camera ray through it.
    const Eigen::AngleAxisd turn(starts[k].rotation * initial.rotation.transpose());
    EXPECT_NEAR(turn.angle(), k == 3 ? M_PI / 2 : M_PI / 2 * static_cast<double>(k), 1e-9);
    if (k > 0) {
      EXPECT_NEAR(std::abs(turn.axis().dot(c.normalized())), 1, 1e-9);
    }
  }
  EXPECT_EQ(RollStarts(initial, centroid, 1).size(), 1u);
}

}  // namespace
}  // namespace evalrun

namespace evalrun {
namespace {

// A 40 x 30 view with a 20 x 10 block of colour `rgb` at depth `z`, starting at column x0.
RenderedView BlockView(int x0, float z, Rgb8 rgb) {
  RenderedView view;
  view.intrinsics.width = 40;
  view.intrinsics.height = 30;
  view.intrinsics.cx = 19.5;
  view.intrinsics.cy = 14.5;
  const size_t pixels = 40 * 30;
  view.rgb.assign(pixels * 3, 0);
  view.depth.assign(pixels, 0.0f);
  view.mask.assign(pixels, 0);
  for (int y = 10; y < 20; ++y)
    for (int x = x0; x < x0 + 20; ++x) {
      const size_t i = static_cast<size_t>(y) * 40 + x;
      view.depth[i] = z;
      view.mask[i] = 255;
      for (int c = 0; c < 3; ++c) view.rgb[3 * i + c] = rgb[c];
    }
  return view;
}

TEST(RenderCompareTest, TheComparerReadsOnlyTheCoveredRectangles) {
  RenderCompareOptions options;
  const RenderedView seen = BlockView(10, 0.8f, {200, 40, 40});
  RenderedView drawn = BlockView(20, 0.8f, {200, 40, 40});
  // As the renderer fills it: the rectangle holding every covered pixel.
  drawn.x_begin = 20, drawn.x_end = 40, drawn.y_begin = 10, drawn.y_end = 20;
  const RenderComparer comparer(seen, seen.mask, options);
  const RenderComparison trusted = comparer.Compare(drawn);
  const RenderComparison scanned = CompareRendering(seen, seen.mask, drawn, options);
  EXPECT_EQ(trusted.union_pixels, 300u);
  EXPECT_EQ(trusted.union_pixels, scanned.union_pixels);
  EXPECT_DOUBLE_EQ(trusted.score, scanned.score);
  // A rectangle that misses part of the mask is believed (it is the renderer's promise): the
  // union is read over [10, 30) only, the seen block's 200 pixels.
  drawn.x_end = 30;
  EXPECT_EQ(comparer.Compare(drawn).union_pixels, 200u);
}

TEST(RenderCompareTest, GeometricAndPhotometricParts) {
  RenderCompareOptions options;
  options.enabled = true;
  const RenderedView seen = BlockView(10, 0.8f, {200, 40, 40});
  const RenderComparison same = CompareRendering(seen, seen.mask, seen, options);
  EXPECT_DOUBLE_EQ(same.geometric, 1.0);
  EXPECT_DOUBLE_EQ(same.photometric, 1.0);
  EXPECT_DOUBLE_EQ(same.score, 1.0);
  EXPECT_EQ(same.union_pixels, 200u);
  // Half the brightness, same chromaticity: the renderer's light need not match the scene's.
  EXPECT_DOUBLE_EQ(
      CompareRendering(seen, seen.mask, BlockView(10, 0.8f, {100, 20, 20}), options).photometric,
      1.0);
  // Same surface, another colour (a look-alike of other print): photometric 0, score 0.5.
  const RenderComparison green =
      CompareRendering(seen, seen.mask, BlockView(10, 0.8f, {40, 200, 40}), options);
  EXPECT_DOUBLE_EQ(green.geometric, 1.0);
  EXPECT_DOUBLE_EQ(green.photometric, 0.0);
  EXPECT_DOUBLE_EQ(green.score, 0.5);
  // 5 cm behind: no pixel agrees in depth.
  EXPECT_DOUBLE_EQ(
      CompareRendering(seen, seen.mask, BlockView(10, 0.85f, {200, 40, 40}), options).score, 0.0);
  // Shifted by half its width: 100 of 300 union pixels overlap.
  const RenderComparison shifted =
      CompareRendering(seen, seen.mask, BlockView(20, 0.8f, {200, 40, 40}), options);
  EXPECT_NEAR(shifted.geometric, 100.0 / 300.0, 1e-12);
  EXPECT_TRUE(shifted.accepted);  // min_score 0 records only
  // 0.5 * 1/3 + 0.5 * 1 (the overlap has the right colour) = 0.667.
  EXPECT_NEAR(shifted.score, 0.5 / 3 + 0.5, 1e-12);
  options.min_score = 0.7;
  EXPECT_FALSE(
      CompareRendering(seen, seen.mask, BlockView(20, 0.8f, {200, 40, 40}), options).accepted);
  EXPECT_TRUE(CompareRendering(seen, seen.mask, seen, options).accepted);
}

}  // namespace
}  // namespace evalrun

namespace evalrun {
namespace {

// ---- render-and-compare refinement (the search; the renders are the runner's) -------------

TEST(RenderRefineTest, PrincipalAxesOfABoxAreItsEdgesLargestFirst) {
  const PoseModel model(MakeObject("slab", MakeBox(Eigen::Vector3d(0.20, 0.04, 0.10))), 4000, 3);
  const ModelAxes axes = PrincipalAxes(model);
  EXPECT_LT(axes.centroid.norm(), 2e-3);
  EXPECT_GT(std::abs(axes.axes.col(0).x()), 0.999);  // 20 cm
  EXPECT_GT(std::abs(axes.axes.col(1).z()), 0.999);  // 10 cm
  EXPECT_GT(std::abs(axes.axes.col(2).y()), 0.999);  // 4 cm
  EXPECT_NEAR(axes.axes.determinant(), 1.0, 1e-9);
}

TEST(RenderRefineTest, SymmetryAxesOfACanAndNoneOfASlab) {
  const PoseModel slab(MakeObject("slab", MakeBox(Eigen::Vector3d(0.20, 0.04, 0.10))), 4000, 3);
  EXPECT_TRUE(SymmetryAxes(PrincipalAxes(slab), 0.1).empty());
  const PoseModel can(MakeObject("can", MakeCylinder(0.033, 0.12, 0.0002)), 4000, 3);
  const ModelAxes can_axes = PrincipalAxes(can);
  const std::vector<int> symmetric = SymmetryAxes(can_axes, 0.1);
  ASSERT_EQ(symmetric.size(), 1u);
  EXPECT_GT(std::abs(can_axes.axes.col(symmetric[0]).z()), 0.999);  // the can's axis
  // A cube is nearly symmetric about all three.
  const PoseModel cube(MakeObject("cube", MakeBox(Eigen::Vector3d(0.08, 0.08, 0.08))), 4000, 3);
  EXPECT_EQ(SymmetryAxes(PrincipalAxes(cube), 0.1).size(), 3u);
}

TEST(RenderRefineTest, TurnKeepsThePivotWhereItIs) {
  const Pose cam_from_model(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix(),
                            Eigen::Vector3d(0.1, -0.05, 0.8));
  const Eigen::Vector3d pivot(0.01, 0.02, -0.03), axis = Eigen::Vector3d(0, 1, 1).normalized();
  const Pose turned = TurnAboutModelAxis(cam_from_model, pivot, axis, 0.7);
  EXPECT_LT((turned * pivot - cam_from_model * pivot).norm(), 1e-12);
  EXPECT_NEAR(RotationAngleBetween(turned.rotation, cam_from_model.rotation), 0.7, 1e-12);
  // A point on the axis through the pivot stays too; one off it moves.
  EXPECT_LT((turned * (pivot + 0.1 * axis) - cam_from_model * (pivot + 0.1 * axis)).norm(), 1e-12);
  EXPECT_GT(
      (turned * Eigen::Vector3d(0.1, 0, 0) - cam_from_model * Eigen::Vector3d(0.1, 0, 0)).norm(),
      1e-3);
}

// A score that peaks at `truth` and falls with the rotation angle from it (a stand-in for the
// rendered comparison, whose optimum is the true pose).
PoseScorer PeakAt(const Pose& truth, int* calls) {
  return [truth, calls](const Pose& pose) {
    ++*calls;
    RenderComparison comparison;
    comparison.score = 1 - RotationAngleBetween(pose.rotation, truth.rotation) / M_PI;
    return comparison;
  };
}

TEST(RenderRefineTest, PatternSearchFindsATurnICPCannotSee) {
  ModelAxes axes;
  axes.centroid = Eigen::Vector3d(0, 0, 0.05);
  axes.spreads = Eigen::Vector3d(3e-3, 2e-3, 1e-3);  // no symmetry axis: no spins
  const Pose truth(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).matrix(),
                   Eigen::Vector3d(0, 0, 0.8));
  // 13 degrees about the model's z (a can's axis) and 3 about its x.
  const Pose start = TurnAboutModelAxis(
      TurnAboutModelAxis(truth, axes.centroid, Eigen::Vector3d::UnitZ(), 13 * M_PI / 180),
      axes.centroid, Eigen::Vector3d::UnitX(), -3 * M_PI / 180);
  RenderRefineOptions options;
  options.enabled = true;
  options.half_turns = false;
  int calls = 0;
  const RenderRefineResult result =
      RefineByRendering(start, axes, PeakAt(truth, &calls), nullptr, options);
  // Steps 8, 4, 2, 1 degrees: within half the last step per axis.
  EXPECT_LT(RotationAngleBetween(result.cam_from_model.rotation, truth.rotation) * 180 / M_PI, 1.0);
  EXPECT_LT((result.cam_from_model * axes.centroid - start * axes.centroid).norm(), 1e-12);
  EXPECT_EQ(result.renders, calls);
  EXPECT_LE(result.renders, options.max_renders);
  EXPECT_EQ(result.half_turn, -1);
  EXPECT_GT(result.comparison.score, 1 - 1.0 / 180);
}

TEST(RenderRefineTest, SpinsFindALargeTurnAboutASymmetryAxis) {
  ModelAxes axes;
  axes.spreads = Eigen::Vector3d(3e-3, 1e-3, 1e-3);  // a can along the first axis
  const Pose truth(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.8));
  // 125 degrees about the can's axis, and a score that is flat farther than 20 degrees from
  // the truth (a label seen from the wrong side matches nowhere): small turns find no way up,
  // the spins land 5 degrees from it.
  const Pose start = TurnAboutModelAxis(truth, axes.centroid, axes.axes.col(0), 125 * M_PI / 180);
  int calls = 0;
  const PoseScorer peak = PeakAt(truth, &calls);
  const PoseScorer flat_far = [&](const Pose& pose) {
    RenderComparison comparison = peak(pose);
    if (RotationAngleBetween(pose.rotation, truth.rotation) > 20 * M_PI / 180)
      comparison.score = 0.5;
    return comparison;
  };
  RenderRefineOptions options;
  options.half_turns = false;
  options.spins = 1;
  EXPECT_GT(RotationAngleBetween(
                RefineByRendering(start, axes, flat_far, nullptr, options).cam_from_model.rotation,
                truth.rotation) *
                180 / M_PI,
            100);
  options.spins = 12;
  const RenderRefineResult result = RefineByRendering(start, axes, flat_far, nullptr, options);
  EXPECT_LT(RotationAngleBetween(result.cam_from_model.rotation, truth.rotation) * 180 / M_PI, 1.0);
  EXPECT_GE(result.renders, 1 + 11);  // the start and its 11 spins at least
  options.spins = 7;
  EXPECT_THROW(options.Check(), OptionError);
}

TEST(RenderRefineTest, HalfTurnHypothesisWinsWhenItScoresBetterAndRespectsTheBudget) {
  ModelAxes axes;  // identity axes through the origin
  axes.spreads = Eigen::Vector3d(3e-3, 2e-3, 1e-3);
  const Pose truth(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.8));
  const Pose flipped = TurnAboutModelAxis(truth, axes.centroid, Eigen::Vector3d::UnitY(), M_PI);
  RenderRefineOptions options;
  int calls = 0, realigned = 0;
  const PoseRealigner realign = [&](const Pose& pose) {
    ++realigned;
    return pose;
  };
  const RenderRefineResult result =
      RefineByRendering(flipped, axes, PeakAt(truth, &calls), realign, options);
  EXPECT_EQ(result.half_turn, 1);
  EXPECT_EQ(realigned, 3);
  EXPECT_LT(RotationAngleBetween(result.cam_from_model.rotation, truth.rotation), 1e-9);
  // Nothing beats the start: the search keeps it (ties keep the earlier pose).
  calls = 0;
  const RenderRefineResult kept =
      RefineByRendering(truth, axes, PeakAt(truth, &calls), realign, options);
  EXPECT_EQ(kept.half_turn, -1);
  EXPECT_LT(RotationAngleBetween(kept.cam_from_model.rotation, truth.rotation), 1e-12);
  options.max_renders = 5;
  calls = 0;
  EXPECT_EQ(RefineByRendering(flipped, axes, PeakAt(truth, &calls), realign, options).renders, 5);
  EXPECT_EQ(calls, 5);
  // A scorer with nothing to compare (NaN) never replaces a pose.
  const RenderRefineResult nan = RefineByRendering(
      flipped, axes, [](const Pose&) { return RenderComparison{}; }, nullptr, options);
  EXPECT_LT(RotationAngleBetween(nan.cam_from_model.rotation, flipped.rotation), 1e-12);
}

TEST(RenderRefineTest, OptionsCheckNamesTheKey) {
  PoseOptions options;
  options.render_refine.min_step_deg = 20;  // above start_step_deg 8
  try {
    options.Check();
    ADD_FAILURE() << "min_step_deg above start_step_deg accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "render_refine.min_step_deg");
  }
}

}  // namespace
}  // namespace evalrun
