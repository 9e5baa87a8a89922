#pragma once

// Helpers shared by the descriptor implementations (private to src/descriptors, no PCL).

#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "descriptors/descriptor.h"

namespace evalrun::descriptors_internal {

// Every descriptor needs a triangle's worth of points: throws DescriptorError naming the
// descriptor and the observation when there are fewer than 3 points, a coordinate (or, when
// needed, a normal) is not finite, or normals are needed and missing.
void RequirePoints(std::string_view descriptor, const Observation& observation, bool needs_normals);

// PCL divides by zero on some degenerate clouds (all points coincident, say) and returns NaN
// bins: throws DescriptorError when a histogram is not finite, and marks non-finite frames
// invalid.
void RequireFinite(std::string_view descriptor, const Observation& observation,
                   Signature* signature);

// Throws DescriptorError "<descriptor>: <observation id>: <message>".
[[noreturn]] void Fail(std::string_view descriptor, const Observation& observation,
                       std::string_view message);

// The point indices sorted by (x, y, z, then normal): feeding points in this order makes a
// descriptor independent of the order they arrived in, bit for bit, and nearly so under
// translation (a translation keeps the order except where two coordinates become equal).
std::vector<uint32_t> CanonicalOrder(const PointSet& points);

// Mean of the points, in double.
Eigen::Vector3d Centroid(const PointSet& points);

// PCL's RSD bins a neighbour at distance d into floor(subdivisions * d / radius) and writes
// past its table when d == radius exactly, which can only happen if some float squared
// distance has a square root equal to the radius. Returns the largest radius <= `radius` for
// which none does (almost always `radius` itself). Used by GRSD and GRSD2.
double SafeRsdRadius(double radius);

}  // namespace evalrun::descriptors_internal
