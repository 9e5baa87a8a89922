#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "geometry/point_index.h"
#include "geometry/pose.h"
#include "geometry/symmetry.h"

namespace evalrun {

// Pose errors measured on the object's model points (metres, model frame: mesh vertices or a
// surface sample), reported in millimetres; lower is better for all of them.

// Largest distance between two of the points, metres (the object diameter of BOP and of the
// "10 % of the diameter" ADD criterion). Exact; pairs are pruned by their distances to the
// centroid, so it is far below the O(n^2) worst case for compact shapes. 0 for fewer than 2.
double ModelDiameter(const std::vector<Eigen::Vector3f>& points);

// At most `max_count` of the points, evenly strided through the input order (deterministic,
// keeps the input when it is small enough). For large meshes before building a MetricModel.
std::vector<Eigen::Vector3f> SubsamplePoints(const std::vector<Eigen::Vector3f>& points,
                                             size_t max_count);

// What the pose metrics need of one object: its points indexed for nearest-neighbour search,
// its diameter and its symmetry. Build once per object (ADD-S then costs no tree build per
// trial); read-only afterwards, so trials on several threads share one instance.
class MetricModel {
 public:
  // `points` may be empty: ADD, ADD-S and MSSD are then NaN, rotation and translation errors
  // still defined.
  MetricModel(const std::vector<Eigen::Vector3f>& points, Symmetry symmetry);

  const PointIndex& index() const { return index_; }
  const Symmetry& symmetry() const { return symmetry_; }
  bool has_points() const { return !index_.empty(); }
  size_t point_count() const { return index_.size(); }
  double diameter_m() const { return diameter_m_; }

 private:
  PointIndex index_;
  Symmetry symmetry_;
  double diameter_m_ = 0;
};

// ADD (Hinterstoisser et al., "Model Based Training, Detection and Pose Estimation of
// Texture-Less 3D Objects in Heavily Cluttered Scenes", ACCV 2012): the mean over the
// model points x of ||(R_est x + t_est) - (R_gt x + t_gt)||, mm. Ignores symmetries. NaN
// without points.
double AddMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
             const std::vector<Eigen::Vector3f>& model_points);

// ADD-S (same paper, for symmetric objects; ADI in bop_toolkit): the mean over the points x of
// the distance from R_gt x + t_gt to the nearest point of the estimated model,
// min_y ||(R_gt x + t_gt) - (R_est y + t_est)||, mm. Needs no declared symmetry and never
// exceeds ADD, but also forgives poses that are not symmetric (a box slid along its own
// surface). NaN without points.
double AddSMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const PointIndex& model_index);
// The same, building the index on the fly (about as costly as the search; prefer MetricModel
// when an object is scored more than once).
double AddSMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const std::vector<Eigen::Vector3f>& model_points);

struct AddResult {
  double add_mm = 0;
  double adds_mm = 0;
};
// ADD and ADD-S in one pass over the points, equal to AddMm and AddSMm bit for bit (both sum
// per-point distances in the input order), hence adds_mm <= add_mm exactly.
AddResult AddAndAddSMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                       const PointIndex& model_index);

// MSSD (Hodan et al., "BOP Challenge 2020 on 6D Object Localization", ECCVW 2020;
// the BOP19 maximum symmetry-aware surface distance): min over the object's symmetries S of
// max over the points x of ||(R_est x + t_est) - (R_gt S x + t_gt')||, mm, where (R_gt S, t_gt')
// is the truth moved by S about the symmetry origin. Continuous symmetries are sampled finely
// enough that no point moves more than `max_sample_error_fraction` of the diameter between
// samples (bop_toolkit: 1 %), which bounds the sampling's overestimate by half of that;
// kSphere is exact (it reduces to the centre's translation error). NaN without points.
double MssdMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const MetricModel& model, double max_sample_error_fraction = 0.01);

// A pinhole camera, pixels (pixel centres at integers), and its image width.
struct Pinhole {
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
  int width = 640;
};

// MSPD (same paper; bop_toolkit pose_error.mspd): min over the object's symmetries S of max over
// the points x of the distance between the projections of R_est x + t_est and of the truth
// moved by S, pixels. Symmetries sampled as MssdMm samples them; a sphere compares the truth
// turned to the estimate's rotation (MssdMm's exact answer), an upper bound of the projected
// minimum. Infinite when a point of the estimate (or of every sampled truth) is on or behind the
// camera plane; NaN without points.
double MspdPx(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const MetricModel& model, const Pinhole& camera,
              double max_sample_error_fraction = 0.01);

}  // namespace evalrun
