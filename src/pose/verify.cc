#include "pose/verify.h"

#include <algorithm>

#include "config/check.h"

namespace evalrun {

void VerifyOptions::Check() const {
  CheckPositive("inlier_distance_mm", inlier_distance_mm);
  CheckRange("min_inlier_fraction", min_inlier_fraction, 0, 1);
  CheckRange("max_points", max_points, 0, 1e9);
}

Verification VerifyPose(const PointSet& observed, const PoseModel& model,
                        const Pose& cam_from_model, const VerifyOptions& options) {
  Verification result;
  result.accepted = !(options.min_inlier_fraction > 0);
  if (!options.enabled || observed.empty()) return result;
  const size_t n = observed.size();
  const size_t keep =
      options.max_points <= 0 ? n : std::min(n, static_cast<size_t>(options.max_points));
  const Pose model_from_cam = cam_from_model.Inverse();
  const double limit = options.inlier_distance_mm / 1000;
  const double limit_sq = limit * limit;
  for (size_t i = 0; i < keep; ++i) {
    const Eigen::Vector3d p = model_from_cam * observed.xyz[i * n / keep].cast<double>();
    // The bound prunes the search to the neighbourhood that decides inlier or not.
    if (model.index().NearestSquaredDistance(p, limit_sq) < limit_sq) ++result.inliers;
  }
  result.points = keep;
  result.inlier_fraction = static_cast<double>(result.inliers) / static_cast<double>(keep);
  result.accepted = result.inlier_fraction >= options.min_inlier_fraction;
  return result;
}

}  // namespace evalrun
