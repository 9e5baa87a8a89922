// OUR-CVFH: its reference frames (direction, handedness, rigid-motion equivariance) and PCL's
// no-cluster fallback.

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "descriptors/ourcvfh.h"
#include "descriptors/test_clouds.h"

namespace evalrun::descriptors_testing {
namespace {

const ViewPoint kView{0.5, 0.6, 1.15, 0.0};

Pose SomeMotion() {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -1.0, 0.5).normalized()).toRotationMatrix();
  return Pose(r, Eigen::Vector3d(0.05, -0.12, 0.3));
}

double AngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationAngleBetween(a, b) * 180.0 / M_PI;
}

TEST(OurCvfh, FramesAreRotationsAtTheRegionsFacingTheCamera) {
  const auto ourcvfh = CreateOurCvfh();
  for (const char* id : {"cube_red", "cone_red", "cylinder_red"}) {
    const Observation o = RenderObservation(id, kView);
    const Signature s = ourcvfh->Compute(o);
    ASSERT_FALSE(s.empty()) << id;
    ASSERT_EQ(s.frames.size(), s.histograms.size()) << id;
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3f& p : o.points.xyz) box.extend(p.cast<double>());
    for (size_t i = 0; i < s.frames.size(); ++i) {
      ASSERT_TRUE(s.frame_valid[i]) << id;
      const Pose& f = s.frames[i];
      EXPECT_NEAR(f.rotation.determinant(), 1.0, 1e-9) << id;
      EXPECT_TRUE((f.rotation.transpose() * f.rotation).isIdentity(1e-9)) << id;
      // The origin is a region's centroid, inside the object's box; z is the region's mean
      // normal, which faces the camera.
      EXPECT_TRUE(box.contains(f.translation)) << id;
      const Eigen::Vector3d to_camera = -f.translation.normalized();
      EXPECT_GT(f.rotation.col(2).dot(to_camera), 0.2) << id;
    }
  }
}

TEST(OurCvfh, FramesFollowARigidMotionOfTheObservation) {
  // Moving the points, normals and viewpoint by M must give frames M * cam_from_frame: the
  // frame_from_cam direction of PCL's transforms, inverted, and the viewpoint shift undone.
  // Views whose smooth regions have a defined in-plane axis (see contract_test.cc: a square face
  // or a disk leaves SGURF's x axis to rounding).
  const auto ourcvfh = CreateOurCvfh();
  const Pose motion = SomeMotion();
  for (const char* id : {"cone_red", "torus_red", "cracker_box", "mustard_bottle"}) {
    const Observation o = RenderObservation(id, kView);
    const Signature before = ourcvfh->Compute(o);
    const Signature after = ourcvfh->Compute(Transformed(o, motion));
    ASSERT_EQ(after.frames.size(), before.frames.size()) << id;
    for (size_t i = 0; i < before.frames.size(); ++i) {
      const Pose expected = motion * before.frames[i];
      double best_angle = std::numeric_limits<double>::infinity(), best_offset = 0;
      for (const Pose& f : after.frames) {
        const double angle = AngleDeg(f.rotation, expected.rotation);
        if (angle < best_angle) {
          best_angle = angle;
          best_offset = (f.translation - expected.translation).norm();
        }
      }
      std::printf("[ frame    ] %s frame %zu: %.3f deg, %.3f mm off\n", id, i, best_angle,
                  best_offset * 1000);
      EXPECT_LT(best_angle, 2.0) << id << " frame " << i;
      EXPECT_LT(best_offset, 0.002) << id << " frame " << i;
    }
  }
}

TEST(OurCvfh, AligningFramesRecoversTheMotion) {
  // The pose path of the pipeline: cam_from_model = cam_from_frame_scene * frame_from_cam_train
  // * train_cam_from_model, here with the training view as the "model".
  const Observation train = RenderObservation("cone_red", kView);
  const Pose motion = SomeMotion();
  const auto ourcvfh = CreateOurCvfh();
  const Signature a = ourcvfh->Compute(train);
  const Signature b = ourcvfh->Compute(Transformed(train, motion));
  ASSERT_FALSE(a.frames.empty());
  ASSERT_EQ(a.frames.size(), b.frames.size());
  const Pose recovered = b.frames[0] * a.frames[0].Inverse();
  EXPECT_LT(AngleDeg(recovered.rotation, motion.rotation), 2.0);
  EXPECT_LT((recovered.translation - motion.translation).norm(), 0.005);
}

TEST(OurCvfh, NoSmoothRegionGivesOneVfhWithAnInvalidFrame) {
  // 60 points: fewer than min_points (100), so PCL finds no cluster and falls back to a VFH.
  const Observation o = Subsampled(RenderObservation("sphere_red", kView), 35);
  ASSERT_LT(o.points.size(), 100u);
  ASSERT_GT(o.points.size(), 40u);
  const Signature s = CreateOurCvfh()->Compute(o);
  ASSERT_EQ(s.histograms.size(), 1u);
  ASSERT_EQ(s.frame_valid.size(), 1u);
  EXPECT_FALSE(s.frame_valid[0]);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : o.points.xyz) centroid += p.cast<double>();
  centroid /= static_cast<double>(o.points.size());
  EXPECT_LT((s.frames[0].translation - centroid).norm(), 1e-5);
  EXPECT_TRUE(s.frames[0].rotation.isIdentity());
}

TEST(OurCvfh, EachRegionHasOneToFourFrames) {
  const Observation o = RenderObservation("cube_red", kView);
  OurCvfhOptions options;
  const Signature s = CreateOurCvfh(options)->Compute(o);
  // A cube shows up to three faces: at most 3 regions x 4 frames.
  EXPECT_GE(s.histograms.size(), 1u);
  EXPECT_LE(s.histograms.size(), 12u);
  // A fresh PCL estimator per call: a second call gives as many frames, not twice as many.
  EXPECT_EQ(CreateOurCvfh(options)->Compute(o).frames.size(), s.frames.size());
}

}  // namespace
}  // namespace evalrun::descriptors_testing
