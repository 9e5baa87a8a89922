#include "pose/render_refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "geometry/angles.h"

namespace evalrun {
namespace {

double Value(const RenderComparison& comparison) {
  return std::isnan(comparison.score) ? -std::numeric_limits<double>::infinity() : comparison.score;
}

}  // namespace

ModelAxes PrincipalAxes(const PoseModel& model) {
  ModelAxes result;
  if (model.empty()) return result;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : model.points()) sum += p.cast<double>();
  result.centroid = sum / static_cast<double>(model.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : model.points()) {
    const Eigen::Vector3d d = p.cast<double>() - result.centroid;
    covariance += d * d.transpose();
    result.radius = std::max(result.radius, d.norm());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  // Eigenvalues ascend: largest spread first.
  result.axes = solver.eigenvectors().rowwise().reverse();
  result.spreads = solver.eigenvalues().reverse() / static_cast<double>(model.size());
  if (result.axes.determinant() < 0) result.axes.col(2) = -result.axes.col(2);
  return result;
}

std::vector<int> SymmetryAxes(const ModelAxes& model_axes, double tolerance) {
  std::vector<int> axes;
  for (int a = 0; a < 3; ++a) {
    const double u = model_axes.spreads[(a + 1) % 3], v = model_axes.spreads[(a + 2) % 3];
    // No spread (an empty or one-point model) is no evidence of a symmetry.
    if (std::max(u, v) > 0 && std::abs(u - v) <= tolerance * std::max(u, v)) axes.push_back(a);
  }
  return axes;
}

Pose TurnAboutModelAxis(const Pose& cam_from_model, const Eigen::Vector3d& pivot,
                        const Eigen::Vector3d& axis, double angle_rad) {
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  // model_from_turned = T(pivot) * R * T(-pivot).
  const Pose model_from_turned(turn, pivot - turn * pivot);
  return cam_from_model * model_from_turned;
}

RenderRefineResult RefineByRendering(const Pose& start, const ModelAxes& model_axes,
                                     const PoseScorer& score, const PoseRealigner& realign,
                                     const RenderRefineOptions& options) {
  RenderRefineResult best;
  best.cam_from_model = start;
  best.comparison = score(start);
  best.renders = 1;
  // Scores `pose` and keeps it when it beats the best so far; true when it did.
  const auto consider = [&](const Pose& pose, int half_turn) {
    const RenderComparison comparison = score(pose);
    ++best.renders;
    if (!(Value(comparison) > Value(best.comparison))) return false;
    best.cam_from_model = pose;
    best.comparison = comparison;
    best.half_turn = half_turn;
    return true;
  };
  std::vector<std::pair<Pose, int>> hypotheses = {{start, -1}};
  if (options.half_turns)
    for (int a = 0; a < 3 && best.renders < options.max_renders; ++a) {
      Pose turned = TurnAboutModelAxis(start, model_axes.centroid, model_axes.axes.col(a), M_PI);
      if (realign) turned = realign(turned);
      consider(turned, a);
      hypotheses.emplace_back(turned, a);
    }
  const std::vector<int> symmetric = SymmetryAxes(model_axes, options.symmetry_tolerance);
  for (const int a : symmetric) {
    // About a symmetry axis a (spins even, Check), its own half turn is one of the spins, and
    // the half turns about the two other axes are a half turn about a apart, another spin: the
    // start and one of them cover every case.
    bool flipped = false;
    for (const auto& [hypothesis, half_turn] : hypotheses) {
      if (half_turn == a || (half_turn >= 0 && flipped)) continue;
      flipped |= half_turn >= 0;
      for (int k = 1; k < options.spins && best.renders < options.max_renders; ++k)
        consider(TurnAboutModelAxis(hypothesis, model_axes.centroid, model_axes.axes.col(a),
                                    2 * M_PI * k / options.spins),
                 half_turn);
    }
  }
  for (double step = options.start_step_deg; step >= options.min_step_deg * (1 - 1e-9); step /= 2) {
    bool improved = true;
    while (improved && best.renders < options.max_renders) {
      improved = false;
      for (int a = 0; a < 3; ++a) {
        for (const double sign : {1.0, -1.0}) {
          if (best.renders >= options.max_renders) break;
          improved |= consider(TurnAboutModelAxis(best.cam_from_model, model_axes.centroid,
                                                  model_axes.axes.col(a), DegToRad(sign * step)),
                               best.half_turn);
        }
      }
    }
  }
  return best;
}

}  // namespace evalrun
