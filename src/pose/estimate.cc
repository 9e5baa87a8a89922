#include "pose/estimate.h"

#include <cmath>

#include <Eigen/Geometry>

#include "config/check.h"
#include "config/document.h"

namespace evalrun {
namespace {

bool FrameUsable(const std::vector<Pose>& frames, const std::vector<bool>& valid, int i) {
  if (i < 0 || static_cast<size_t>(i) >= frames.size()) return false;
  return valid.empty() || (static_cast<size_t>(i) < valid.size() && valid[i]);
}

}  // namespace

Pose CentroidInitialPose(const TrainingView& train, const Eigen::Vector3f& observed_centroid_cam) {
  // Moving the object by d moves its centroid by d and leaves its rotation.
  const Eigen::Vector3d shift = (observed_centroid_cam - train.centroid_cam).cast<double>();
  return Pose(train.cam_from_model.rotation, train.cam_from_model.translation + shift);
}

std::optional<Pose> FrameInitialPose(const TrainingView& train, int train_histogram,
                                     const Pose& scene_cam_from_frame, bool scene_frame_valid) {
  if (!scene_frame_valid || !FrameUsable(train.frames, train.frame_valid, train_histogram))
    return std::nullopt;
  const Pose& train_cam_from_frame = train.frames[static_cast<size_t>(train_histogram)];
  return scene_cam_from_frame * train_cam_from_frame.Inverse() * train.cam_from_model;
}

std::optional<Pose> FrameInitialPose(const TrainingView& train, int train_histogram,
                                     const std::vector<Pose>& scene_frames,
                                     const std::vector<bool>& scene_frame_valid,
                                     int scene_histogram) {
  if (!FrameUsable(scene_frames, scene_frame_valid, scene_histogram)) return std::nullopt;
  return FrameInitialPose(train, train_histogram,
                          scene_frames[static_cast<size_t>(scene_histogram)], true);
}

std::vector<Pose> RollStarts(const Pose& initial, const Eigen::Vector3f& centroid_cam, int count) {
  std::vector<Pose> starts{initial};
  const Eigen::Vector3d centre = centroid_cam.cast<double>();
  if (!(centre.norm() > 0)) return starts;
  const Eigen::Vector3d axis = centre.normalized();
  for (int k = 1; k < count; ++k) {
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(2 * M_PI * k / count, axis).toRotationMatrix();
    // About the centroid, not the camera: the object stays where it was seen.
    const Pose about_centroid(turn, centre - turn * centre);
    starts.push_back(about_centroid * initial);
  }
  return starts;
}

InitialPose EstimateInitialPose(InitialPoseMethod method, const TrainingView& train,
                                int train_histogram, const Eigen::Vector3f& observed_centroid_cam,
                                const std::vector<Pose>& scene_frames,
                                const std::vector<bool>& scene_frame_valid, int scene_histogram) {
  if (method == InitialPoseMethod::kFrame) {
    if (auto pose = FrameInitialPose(train, train_histogram, scene_frames, scene_frame_valid,
                                     scene_histogram))
      return {*pose, true};
  }
  return {CentroidInitialPose(train, observed_centroid_cam), false};
}

void PoseOptions::Check() const {
  CheckRange("model_points", model_points, 1, 1e8);
  CheckRange("roll_starts", roll_starts, 1, 360);
  try {
    refine.Check();
  } catch (const OptionError& e) {
    // Keys relative to this struct, as the config reader reports them.
    throw OptionError(JoinKey("refine", e.key()), e.what());
  }
  try {
    scaling_series.Check();
  } catch (const OptionError& e) {
    throw OptionError(JoinKey("scaling_series", e.key()), e.what());
  }
  try {
    render_refine.Check();
  } catch (const OptionError& e) {
    throw OptionError(JoinKey("render_refine", e.key()), e.what());
  }
  try {
    yaw.Check();
  } catch (const OptionError& e) {
    throw OptionError(JoinKey("yaw", e.key()), e.what());
  }
}

}  // namespace evalrun
