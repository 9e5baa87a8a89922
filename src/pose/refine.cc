#include "pose/refine.h"

#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "config/check.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// One correspondence in the model frame: an observed point, its nearest model point and that
// point's normal.
struct Pair {
  Eigen::Vector3d p, q, n;
};

// Evenly strided, so the subsample covers the whole view whatever order the points came in.
std::vector<Eigen::Vector3d> Subsample(const std::vector<Eigen::Vector3f>& xyz, size_t max_points) {
  const size_t n = xyz.size();
  const size_t keep = max_points == 0 ? n : std::min(n, max_points);
  std::vector<Eigen::Vector3d> out;
  out.reserve(keep);
  for (size_t i = 0; i < keep; ++i) out.push_back(xyz[i * n / keep].cast<double>());
  return out;
}

// Finds each observed point's nearest model point closer than sqrt(max_sq). `previous` holds
// each point's last match, the hint that lets most searches end in its neighbourhood (points
// keep or barely change their match between steps); the matches are exact either way.
void Correspond(const std::vector<Eigen::Vector3d>& cam_points, const Pose& model_from_cam,
                const PoseModel& model, double max_sq, std::vector<size_t>* previous,
                std::vector<Pair>* pairs, double* sum_sq) {
  pairs->clear();
  *sum_sq = 0;
  for (size_t i = 0; i < cam_points.size(); ++i) {
    const Eigen::Vector3d p = model_from_cam * cam_points[i];
    size_t nearest = PoseModel::kNoPoint;
    const double d = model.Nearest(p, (*previous)[i], max_sq, &nearest);
    (*previous)[i] = nearest;
    if (nearest == PoseModel::kNoPoint) continue;
    pairs->push_back({p, model.index().points()[nearest], model.tree_normal(nearest)});
    *sum_sq += d;
  }
}

// The rigid motion minimising sum |step * p - q|^2 (Kabsch; Umeyama 1991 without scale).
bool PointToPointStep(const std::vector<Pair>& pairs, Pose* step) {
  Eigen::Vector3d mean_p = Eigen::Vector3d::Zero(), mean_q = Eigen::Vector3d::Zero();
  for (const Pair& pair : pairs) {
    mean_p += pair.p;
    mean_q += pair.q;
  }
  mean_p /= static_cast<double>(pairs.size());
  mean_q /= static_cast<double>(pairs.size());
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();  // sum (p - mean_p) (q - mean_q)^T
  for (const Pair& pair : pairs) cross += (pair.p - mean_p) * (pair.q - mean_q).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  // A reflection fits coplanar or noisy points as well; the proper rotation is the answer.
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) fix(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixV() * fix * svd.matrixU().transpose();
  *step = Pose(r, mean_q - r * mean_p);
  return step->rotation.allFinite() && step->translation.allFinite();
}

// The rigid motion minimising sum ((step * p - q) . n)^2, linearised in the rotation about the
// points' centroid (Low 2004), then applied as an exact rotation. Rotation unknowns are scaled
// by the points' RMS radius so all six have length units, and the normal equations are solved
// by a truncated eigen-decomposition: directions the surface does not constrain (sliding along
// a plane, turning about a cylinder's axis) get no motion instead of an arbitrary one.
bool PointToPlaneStep(const std::vector<Pair>& pairs, Pose* step) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Pair& pair : pairs) centre += pair.p;
  centre /= static_cast<double>(pairs.size());
  double radius_sq = 0;
  for (const Pair& pair : pairs) radius_sq += (pair.p - centre).squaredNorm();
  double radius = std::sqrt(radius_sq / static_cast<double>(pairs.size()));
  if (!(radius > 1e-9)) radius = 1;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  Matrix6d ata = Matrix6d::Zero();
  Vector6d atb = Vector6d::Zero();
  for (const Pair& pair : pairs) {
    Vector6d a;
    a.head<3>() = (pair.p - centre).cross(pair.n) / radius;
    a.tail<3>() = pair.n;
    const double b = -(pair.p - pair.q).dot(pair.n);
    ata.selfadjointView<Eigen::Lower>().rankUpdate(a);
    atb += a * b;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(ata.selfadjointView<Eigen::Lower>());
  if (eigen.info() != Eigen::Success) return false;
  const double largest = eigen.eigenvalues()[5];
  if (!(largest > 0)) return false;
  Vector6d x = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    const double lambda = eigen.eigenvalues()[k];
    if (lambda > 1e-8 * largest)
      x += eigen.eigenvectors().col(k) * (eigen.eigenvectors().col(k).dot(atb) / lambda);
  }
  const Eigen::Vector3d w = x.head<3>() / radius;
  const double angle = w.norm();
  const Eigen::Matrix3d r = angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                      : Eigen::Matrix3d::Identity();
  *step = Pose(r, centre - r * centre + x.tail<3>());
  return step->rotation.allFinite() && step->translation.allFinite();
}

// How far the step moves the farthest matched point.
double MaxDisplacement(const std::vector<Pair>& pairs, const Pose& step) {
  double max_sq = 0;
  for (const Pair& pair : pairs) max_sq = std::max(max_sq, SquaredDistance(step * pair.p, pair.p));
  return std::sqrt(max_sq);
}

RefineResult Failure(const Pose& initial, int iterations, std::string message) {
  RefineResult result;
  result.cam_from_model = initial;
  result.ok = false;
  result.iterations = iterations;
  result.rmse_mm = std::numeric_limits<double>::quiet_NaN();
  result.message = std::move(message);
  return result;
}

}  // namespace

void RefineOptions::Check() const {
  CheckPositive("max_correspondence_mm", max_correspondence_mm);
  CheckRange("max_iterations", max_iterations, 1, 100000);
  CheckRange("max_time_ms", max_time_ms, 0, 1e9);
  CheckRange("max_points", max_points, 1, 1e8);
  CheckRange("convergence_mm", convergence_mm, 0, 1e6);
  CheckRange("min_correspondences", min_correspondences, 3, 1e8);
}

RefineResult RefinePose(const PointSet& observed, const PoseModel& model,
                        const Pose& initial_cam_from_model, const RefineOptions& options) {
  const Timer timer;
  const std::vector<Eigen::Vector3d> cam_points =
      Subsample(observed.xyz, static_cast<size_t>(std::max(options.max_points, 1)));
  const double max_mm = options.max_correspondence_mm;
  const double max_sq = (max_mm / 1000) * (max_mm / 1000);
  std::vector<size_t> previous(cam_points.size(), PoseModel::kNoPoint);
  std::vector<Pair> pairs;
  pairs.reserve(cam_points.size());
  double sum_sq = 0;
  const char* name = options.method == RefineMethod::kPointToPlane ? "point-to-plane ICP" : "ICP";

  if (options.method != RefineMethod::kNone) {
    if (cam_points.empty()) return Failure(initial_cam_from_model, 0, "ICP: no observed points");
    if (model.empty()) return Failure(initial_cam_from_model, 0, "ICP: the model has no points");
  }
  const size_t min_pairs = static_cast<size_t>(std::max(options.min_correspondences, 3));
  Pose model_from_cam = initial_cam_from_model.Inverse();
  int iterations = 0;
  bool converged = false;
  std::string note;
  if (options.method != RefineMethod::kNone) {
    for (;;) {
      Correspond(cam_points, model_from_cam, model, max_sq, &previous, &pairs, &sum_sq);
      if (pairs.size() < min_pairs)
        return Failure(initial_cam_from_model, iterations,
                       fmt::format("{}: too few correspondences ({} of {} points within {} mm)",
                                   name, pairs.size(), cam_points.size(), max_mm));
      Pose step;
      const bool solved = options.method == RefineMethod::kPointToPlane
                              ? PointToPlaneStep(pairs, &step)
                              : PointToPointStep(pairs, &step);
      if (!solved)
        return Failure(initial_cam_from_model, iterations,
                       fmt::format("{}: degenerate step at iteration {}", name, iterations + 1));
      model_from_cam = step * model_from_cam;
      ++iterations;
      if (MaxDisplacement(pairs, step) * 1000 < options.convergence_mm) {
        converged = true;
        break;
      }
      if (iterations >= options.max_iterations) break;
      // Checked after a step, so every refinement makes at least one.
      if (options.max_time_ms > 0 && timer.ElapsedMs() > options.max_time_ms) {
        note = fmt::format("{}: stopped at the time cap ({} ms) after {} iterations", name,
                           options.max_time_ms, iterations);
        break;
      }
    }
  }

  // The fit at the returned pose (the loop's last matches were made before its last step).
  RefineResult result;
  result.iterations = iterations;
  result.cam_from_model = model_from_cam.Inverse();
  if (options.method == RefineMethod::kNone) result.cam_from_model = initial_cam_from_model;
  if (!model.empty())
    Correspond(cam_points, model_from_cam, model, max_sq, &previous, &pairs, &sum_sq);
  result.correspondences = pairs.size();
  result.rmse_mm = pairs.empty() ? std::numeric_limits<double>::quiet_NaN()
                                 : 1000 * std::sqrt(sum_sq / static_cast<double>(pairs.size()));
  if (options.method != RefineMethod::kNone && pairs.size() < min_pairs)
    return Failure(initial_cam_from_model, iterations,
                   fmt::format("{}: diverged ({} of {} points within {} mm at the end)", name,
                               pairs.size(), cam_points.size(), max_mm));
  result.ok = true;
  result.converged = converged;
  result.message = std::move(note);
  return result;
}

}  // namespace evalrun
