#include "metrics/model_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "metrics/pose_error.h"
#include "util/error.h"

namespace evalrun {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The model-frame map x -> est^-1 (gt x): ||est x - gt x|| = ||x - est_from_gt x|| because est
// preserves distances, so every ADD variant works in the model frame, where the index lives.
Pose EstModelFromGtModel(const Pose& est_cam_from_model, const Pose& gt_cam_from_model) {
  return est_cam_from_model.Inverse() * gt_cam_from_model;
}

// Summed in input order by every function here, so ADD, ADD-S and AddAndAddSMm agree exactly.
double MeanMm(const std::vector<double>& distances_m) {
  double sum = 0;
  for (double d : distances_m) sum += d;
  return 1000.0 * sum / static_cast<double>(distances_m.size());
}

}  // namespace

double ModelDiameter(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 2) return 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p.cast<double>();
  centroid /= static_cast<double>(points.size());
  // Farthest from the centroid first: a pair (i, j) is at most r_i + r_j apart, so once that
  // bound falls to the best distance found, no later pair can beat it.
  std::vector<std::pair<double, Eigen::Vector3d>> by_radius;
  by_radius.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    by_radius.emplace_back((q - centroid).norm(), q);
  }
  std::sort(by_radius.begin(), by_radius.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  double best_sq = 0, best = 0;
  for (size_t i = 0; i + 1 < by_radius.size(); ++i) {
    if (by_radius[i].first + by_radius[i + 1].first <= best) break;
    for (size_t j = i + 1; j < by_radius.size(); ++j) {
      if (by_radius[i].first + by_radius[j].first <= best) break;
      const double d_sq = (by_radius[i].second - by_radius[j].second).squaredNorm();
      if (d_sq > best_sq) {
        best_sq = d_sq;
        best = std::sqrt(d_sq);
      }
    }
  }
  return best;
}

std::vector<Eigen::Vector3f> SubsamplePoints(const std::vector<Eigen::Vector3f>& points,
                                             size_t max_count) {
  EVALRUN_CHECK(max_count > 0, "SubsamplePoints needs max_count > 0");
  if (points.size() <= max_count) return points;
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(max_count);
  for (size_t i = 0; i < max_count; ++i) kept.push_back(points[i * points.size() / max_count]);
  return kept;
}

MetricModel::MetricModel(const std::vector<Eigen::Vector3f>& points, Symmetry symmetry)
    : index_(points), symmetry_(std::move(symmetry)), diameter_m_(ModelDiameter(points)) {}

double AddMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
             const std::vector<Eigen::Vector3f>& model_points) {
  if (model_points.empty()) return kNaN;
  const Pose est_from_gt = EstModelFromGtModel(est_cam_from_model, gt_cam_from_model);
  std::vector<double> distances(model_points.size());
  for (size_t i = 0; i < model_points.size(); ++i) {
    const Eigen::Vector3d x = model_points[i].cast<double>();
    distances[i] = std::sqrt(SquaredDistance(est_from_gt * x, x));
  }
  return MeanMm(distances);
}

AddResult AddAndAddSMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
                       const PointIndex& model_index) {
  if (model_index.empty()) return {kNaN, kNaN};
  const Pose est_from_gt = EstModelFromGtModel(est_cam_from_model, gt_cam_from_model);
  const std::vector<Eigen::Vector3d>& points = model_index.points();
  std::vector<double> own(points.size()), nearest(points.size());
  size_t previous = 0;
  // Tree order keeps consecutive queries close together, so the previous query's nearest point
  // is a tight starting bound; the point's own image is another (and the exact answer when the
  // pose is nearly right). Both are distances to actual points, so the search stays exact.
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& x = points[i];
    const Eigen::Vector3d q = est_from_gt * x;
    const double own_sq = SquaredDistance(q, x);
    size_t best = i;
    double bound_sq = own_sq;
    const double previous_sq = SquaredDistance(points[previous], q);
    if (previous_sq < bound_sq) {
      bound_sq = previous_sq;
      best = previous;
    }
    const double nearest_sq = model_index.NearestSquaredDistance(q, bound_sq, &best);
    previous = best;
    own[model_index.original_index(i)] = std::sqrt(own_sq);
    nearest[model_index.original_index(i)] = std::sqrt(nearest_sq);
  }
  return {MeanMm(own), MeanMm(nearest)};
}

double AddSMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const PointIndex& model_index) {
  return AddAndAddSMm(est_cam_from_model, gt_cam_from_model, model_index).adds_mm;
}

double AddSMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const std::vector<Eigen::Vector3f>& model_points) {
  return AddSMm(est_cam_from_model, gt_cam_from_model, PointIndex(model_points));
}

namespace {

// The angular step of a continuous symmetry's samples: a turn by it moves no model point more
// than `max_sample_error_fraction` of the diameter (bop_toolkit's max_sym_disc_step: 1 %).
// Whole turns for the other kinds.
double SymmetryStep(const MetricModel& model, double max_sample_error_fraction) {
  const Symmetry& symmetry = model.symmetry();
  double step = 2.0 * M_PI;
  if (symmetry.kind != Symmetry::Kind::kContinuous) return step;
  EVALRUN_CHECK(max_sample_error_fraction > 0, "symmetry sampling error must be > 0");
  const Eigen::Vector3d axis = symmetry.axis.normalized();
  double max_radius = 0;
  for (const auto& x : model.index().points()) {
    const Eigen::Vector3d v = x - symmetry.origin;
    max_radius = std::max(max_radius, (v - v.dot(axis) * axis).norm());
  }
  if (max_radius > 0)
    step = std::min(step, max_sample_error_fraction * model.diameter_m() / max_radius);
  return step;
}

}  // namespace

double MssdMm(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const MetricModel& model, double max_sample_error_fraction) {
  if (!model.has_points()) return kNaN;
  const Symmetry& symmetry = model.symmetry();
  // Rotating the truth about the sphere's centre until it matches R_est leaves every point off
  // by the centre's offset, and no rotation does better on a centred sample.
  if (symmetry.kind == Symmetry::Kind::kSphere)
    return TranslationErrorMm(est_cam_from_model, gt_cam_from_model, symmetry);
  const std::vector<Eigen::Vector3d>& points = model.index().points();
  double best_sq = std::numeric_limits<double>::infinity();
  for (const Pose& gt_model_from_model :
       SymmetryTransforms(symmetry, SymmetryStep(model, max_sample_error_fraction))) {
    const Pose est_from_gt =
        EstModelFromGtModel(est_cam_from_model, gt_cam_from_model * gt_model_from_model);
    double worst_sq = 0;
    for (const auto& x : points) {
      worst_sq = std::max(worst_sq, SquaredDistance(est_from_gt * x, x));
      if (worst_sq >= best_sq) break;  // this symmetry cannot win any more
    }
    best_sq = std::min(best_sq, worst_sq);
  }
  return 1000.0 * std::sqrt(best_sq);
}

double MspdPx(const Pose& est_cam_from_model, const Pose& gt_cam_from_model,
              const MetricModel& model, const Pinhole& camera, double max_sample_error_fraction) {
  if (!model.has_points()) return kNaN;
  const std::vector<Eigen::Vector3d>& points = model.index().points();
  const auto project = [&camera](const Eigen::Vector3d& c) {
    return Eigen::Vector2d(camera.fx * c.x() / c.z() + camera.cx,
                           camera.fy * c.y() / c.z() + camera.cy);
  };
  // A pose with a point on or behind the camera plane has no image (bop_toolkit's division
  // would give NaN or a mirrored image that can match): never recalled.
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  constexpr double kMinDepth = 1e-9;
  std::vector<Eigen::Vector2d> est(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d c = est_cam_from_model * points[i];
    if (!(c.z() > kMinDepth)) return kInfinity;
    est[i] = project(c);
  }
  std::vector<Pose> symmetries;
  if (model.symmetry().kind == Symmetry::Kind::kSphere) {
    // No finite sampling of every rotation: the truth turned about the centre to R_est, the
    // rotation MssdMm's exact answer uses (an upper bound of the projected minimum).
    const Eigen::Vector3d o = model.symmetry().origin;
    const Eigen::Matrix3d turn =
        gt_cam_from_model.rotation.transpose() * est_cam_from_model.rotation;
    symmetries = {Pose::Identity(), Pose(turn, o - turn * o)};
  } else {
    symmetries =
        SymmetryTransforms(model.symmetry(), SymmetryStep(model, max_sample_error_fraction));
  }
  double best_sq = std::numeric_limits<double>::infinity();
  for (const Pose& gt_model_from_model : symmetries) {
    const Pose gt = gt_cam_from_model * gt_model_from_model;
    double worst_sq = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d c = gt * points[i];
      const double d = c.z() > kMinDepth ? (project(c) - est[i]).squaredNorm() : kInfinity;
      if (!(d <= worst_sq)) worst_sq = d;  // NaN (a degenerate pose) propagates
      if (!(worst_sq < best_sq)) break;    // this symmetry cannot win any more
    }
    best_sq = std::min(best_sq, worst_sq);
  }
  return std::sqrt(best_sq);
}

}  // namespace evalrun
