#include "descriptors/descriptor_common.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace evalrun::descriptors_internal {

void Fail(std::string_view descriptor, const Observation& observation, std::string_view message) {
  throw DescriptorError(std::string(descriptor) + ": " +
                        (observation.id.empty() ? std::string("(unnamed)") : observation.id) +
                        ": " + std::string(message));
}

void RequirePoints(std::string_view descriptor, const Observation& observation,
                   bool needs_normals) {
  const PointSet& points = observation.points;
  if (points.size() < 3) {
    Fail(descriptor, observation, std::to_string(points.size()) + " points, at least 3 are needed");
  }
  for (const Eigen::Vector3f& p : points.xyz) {
    if (!p.allFinite()) Fail(descriptor, observation, "a point has non-finite coordinates");
  }
  if (!needs_normals) return;
  if (!points.has_normals()) Fail(descriptor, observation, "the points have no normals");
  for (const Eigen::Vector3f& n : points.normals) {
    if (!n.allFinite()) Fail(descriptor, observation, "a normal is not finite");
  }
}

void RequireFinite(std::string_view descriptor, const Observation& observation,
                   Signature* signature) {
  for (const std::vector<float>& histogram : signature->histograms) {
    for (float value : histogram) {
      if (!std::isfinite(value))
        Fail(descriptor, observation, "non-finite histogram (degenerate point layout)");
    }
  }
  for (size_t i = 0; i < signature->frames.size(); ++i) {
    const Pose& frame = signature->frames[i];
    if (!frame.rotation.allFinite() || !frame.translation.allFinite()) {
      signature->frames[i] = Pose();
      signature->frame_valid[i] = false;
    }
  }
}

std::vector<uint32_t> CanonicalOrder(const PointSet& points) {
  std::vector<uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  const bool with_normals = points.has_normals();
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const Eigen::Vector3f& pa = points.xyz[a];
    const Eigen::Vector3f& pb = points.xyz[b];
    for (int i = 0; i < 3; ++i) {
      if (pa[i] != pb[i]) return pa[i] < pb[i];
    }
    if (!with_normals) return false;
    const Eigen::Vector3f& na = points.normals[a];
    const Eigen::Vector3f& nb = points.normals[b];
    for (int i = 0; i < 3; ++i) {
      if (na[i] != nb[i]) return na[i] < nb[i];
    }
    return false;
  });
  return order;
}

Eigen::Vector3d Centroid(const PointSet& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : points.xyz) sum += p.cast<double>();
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

double SafeRsdRadius(double radius) {
  for (;;) {
    const float r2 = static_cast<float>(radius * radius);
    bool exact = false;
    float x = r2;
    for (int i = 0; i < 4; ++i) x = std::nextafter(x, 0.0f);
    for (int i = 0; i < 9 && !exact; ++i, x = std::nextafter(x, 1.0f)) {
      exact = std::sqrt(static_cast<double>(x)) == radius ||
              static_cast<double>(std::sqrt(x)) == radius;
    }
    if (!exact) return radius;
    radius = std::nextafter(radius, 0.0);
  }
}

}  // namespace evalrun::descriptors_internal
