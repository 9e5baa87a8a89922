#pragma once

// Object pose from a matched training view: the initial pose (the view's own rotation placed
// on the observed centroid, or OUR-CVFH's SGURF alignment), then refinement (refine.h) and
// verification (verify.h), both included here so this header is the folder's whole API.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "config/fields.h"
#include "geometry/pose.h"
#include "pose/pose_model.h"
#include "pose/refine.h"
#include "pose/render_refine.h"
#include "pose/scaling_series.h"
#include "pose/verify.h"
#include "pose/yaw_vote.h"

namespace evalrun {

// What the training database keeps of each training view for pose estimation.
struct TrainingView {
  Pose cam_from_model;  // the training camera's pose of the model
  // Centroid of the view's segmented points, training camera frame.
  Eigen::Vector3f centroid_cam = Eigen::Vector3f::Zero();
  // Descriptor frames (OUR-CVFH SGURFs, cam_from_frame), one per histogram; may be empty.
  std::vector<Pose> frames;
  std::vector<bool> frame_valid;  // parallel to frames; empty: every frame is valid
};

// Initial pose from a matched training view: its rotation, and the translation that puts the
// model's visible centroid (as seen in training) on the observed centroid. Exact when the
// object was moved by a translation only; the small change of perspective that comes with a
// move is left to refinement.
Pose CentroidInitialPose(const TrainingView& train, const Eigen::Vector3f& observed_centroid_cam);

// SGURF alignment (OUR-CVFH, Aldoma et al. 2012): the scene frame and the training frame are
// the same surface patch, so cam_from_model = scene_cam_from_frame * train_cam_from_frame^-1 *
// train.cam_from_model. nullopt when the training frame is missing or invalid, or the scene
// frame is invalid (the caller falls back to the centroid).
std::optional<Pose> FrameInitialPose(const TrainingView& train, int train_histogram,
                                     const Pose& scene_cam_from_frame, bool scene_frame_valid);
// The same from a query Signature's frames and frame_valid and the Match's query_histogram.
// A scene_histogram with no frame is invalid; an empty scene_frame_valid means all valid.
std::optional<Pose> FrameInitialPose(const TrainingView& train, int train_histogram,
                                     const std::vector<Pose>& scene_frames,
                                     const std::vector<bool>& scene_frame_valid,
                                     int scene_histogram);

enum class InitialPoseMethod {
  kCentroid,
  kFrame,  // the SGURF alignment where both frames are valid, else the centroid
  // Scaling Series (scaling_series.h) over the predicted object's model from the observed
  // centroid, orientation unknown: the matched view is used for recognition only.
  kScalingSeries,
  // The CCH paper's yaw vote (yaw_vote.h) over the predicted object's training views, for
  // intersection-matched image descriptors (cch, xy_histogram): the best view turned about the
  // model's vertical to the voted yaw.
  kYawVote,
};

// The "pose" config block: {"initial": ..., "model_points": ..., "refine": {...}}.
struct PoseOptions {
  InitialPoseMethod initial = InitialPoseMethod::kFrame;
  int model_points = 5000;
  int roll_starts = 1;
  RefineOptions refine;
  RenderRefineOptions render_refine;
  ScalingSeriesOptions scaling_series;
  YawVoteOptions yaw;

  template <class V>
  void VisitFields(V& v) {
    v("initial", initial,
      "initial pose: the matched view's rotation on the observed centroid, the SGURF "
      "alignment of the matched frames (falls back to the centroid without valid frames), or "
      "a Scaling Series search of the predicted object's pose, or the yaw vote over its training "
      "views (cch, xy_histogram)",
      {{"centroid", InitialPoseMethod::kCentroid},
       {"frame", InitialPoseMethod::kFrame},
       {"scaling_series", InitialPoseMethod::kScalingSeries},
       {"yaw_vote", InitialPoseMethod::kYawVote}});
    v("roll_starts", roll_starts,
      "refine the centroid pose from this many turns about the camera ray through the observed "
      "centroid (every 360/n degrees) and keep the best verified fit: the matched view fixes "
      "the view direction but not the roll about it for descriptors without a reference frame "
      "(ESF, VFH, GRSD, VCSH ...) when the training views do not sample the roll; 1: off");
    v("model_points", model_points,
      "points sampled on each model's surface for refinement and verification (PoseModel)");
    v("refine", refine, "refinement of the initial pose");
    v("render_refine", render_refine,
      "render-and-compare search after refinement (half turns, small turns about the model's "
      "principal axes) for what ICP cannot see");
    v("scaling_series", scaling_series,
      "the Scaling Series search (initial \"scaling_series\" and the scaling_series pipeline)");
    v("yaw", yaw, "the yaw vote (initial \"yaw_vote\")");
  }
  void Check() const;
};

// `initial` turned about the camera ray through `centroid_cam` by 360/count degree steps, the
// unturned pose first; count >= 1.
std::vector<Pose> RollStarts(const Pose& initial, const Eigen::Vector3f& centroid_cam, int count);

struct InitialPose {
  Pose cam_from_model;
  bool from_frame = false;  // false: the centroid pose (chosen, or the fallback)
};

// The initial pose `method` asks for, with the fallback applied. kScalingSeries needs the
// model's distance field and is the caller's (EstimateScalingSeries): here it is the centroid. The
// frame arguments are the matched training histogram and the query Signature's frames / frame_valid
// / histogram.
InitialPose EstimateInitialPose(InitialPoseMethod method, const TrainingView& train,
                                int train_histogram, const Eigen::Vector3f& observed_centroid_cam,
                                const std::vector<Pose>& scene_frames,
                                const std::vector<bool>& scene_frame_valid, int scene_histogram);

}  // namespace evalrun
