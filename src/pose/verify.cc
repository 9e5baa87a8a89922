#include "pose/verify.h"

#include "config/document.h"

#include <algorithm>
#include <cmath>

#include "config/check.h"

namespace evalrun {

void VerifyOptions::Check() const {
  CheckPositive("inlier_distance_mm", inlier_distance_mm);
  CheckRange("min_inlier_fraction", min_inlier_fraction, 0, 1);
  CheckRange("max_points", max_points, 0, 1e9);
  try {
    render_compare.Check();
  } catch (const OptionError& e) {
    throw OptionError(JoinKey("render_compare", e.key()), e.what());
  }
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

namespace {
constexpr double kMinFacing = 0.3;  // cosine between the normal and the ray to the camera
}  // namespace

DepthSupport DepthConsistency(const std::vector<float>& depth, const Intrinsics& intrinsics,
                              const PoseModel& model, const Pose& cam_from_model, double tolerance,
                              const std::function<bool(size_t pixel)>& in_region) {
  DepthSupport result;
  const size_t pixels = static_cast<size_t>(intrinsics.width) * intrinsics.height;
  if (depth.size() != pixels) return result;
  for (size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d x = cam_from_model * model.points()[i].cast<double>();
    const Eigen::Vector3d n = cam_from_model.rotation * model.normals()[i].cast<double>();
    // Behind the camera, facing away, or seen at a grazing angle (past ~73 degrees a face
    // covers too few pixels, at depth edges, to be judged).
    if (x.z() <= 0 || n.dot(x) > -kMinFacing * x.norm()) continue;
    const long u = std::lround(intrinsics.fx * x.x() / x.z() + intrinsics.cx);
    const long v = std::lround(intrinsics.fy * x.y() / x.z() + intrinsics.cy);
    if (u < 0 || v < 0 || u >= intrinsics.width || v >= intrinsics.height) continue;
    // The 3 x 3 neighbourhood: a point on the silhouette may round onto the background, and
    // sensors drop readings at depth edges.
    bool supported = false, occluded = false;
    for (long dv = -1; dv <= 1 && !supported; ++dv)
      for (long du = -1; du <= 1; ++du) {
        const long uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= intrinsics.width || vv >= intrinsics.height) continue;
        const double observed = depth[static_cast<size_t>(vv) * intrinsics.width + uu];
        if (observed > 0 && std::abs(observed - x.z()) <= tolerance) {
          supported = true;
          break;
        }
        if (du == 0 && dv == 0 && observed > 0 && observed < x.z()) occluded = true;
      }
    if (supported) {
      ++result.supported;
      if (in_region &&
          in_region(static_cast<size_t>(v) * intrinsics.width + static_cast<size_t>(u)))
        ++result.supported_in_region;
    } else if (occluded) {
      ++result.occluded;
    } else {
      ++result.violated;
    }
  }
  const size_t counted = result.supported + result.violated;
  if (counted > 0)
    result.fraction = static_cast<double>(result.supported) / static_cast<double>(counted);
  return result;
}

}  // namespace evalrun
