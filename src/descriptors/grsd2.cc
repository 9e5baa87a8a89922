#include "descriptors/grsd2.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <pcl/features/feature.h>
#include <pcl/features/rsd.h>

#include "descriptors/descriptor_common.h"
#include "descriptors/pcl_conversion.h"
#include "descriptors/voxel_grid.h"
#include "preprocess/neighbour_grid.h"

namespace evalrun {
namespace vosch_internal {

std::vector<float> Grsd2Histogram(const VoxelGrid& grid, const std::vector<int8_t>& classes,
                                  const ReferenceMask* reference) {
  if (classes.size() != grid.size() || (reference != nullptr && reference->size() != grid.size()))
    throw std::invalid_argument("Grsd2Histogram: one class and flag per voxel expected");
  double transitions[6][6] = {};
  for (size_t v = 0; v < grid.size(); ++v) {
    if (reference != nullptr && !(*reference)[v]) continue;
    const int from = classes[v];
    for (int32_t neighbour : grid.neighbours[v])
      transitions[from][neighbour < 0 ? int{kEmpty} : int{classes[neighbour]}] += 1;
  }
  std::vector<float> histogram;
  histogram.reserve(20);
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6 && histogram.size() < 20; ++j)
      histogram.push_back(static_cast<float>(transitions[i][j]));
  }
  return histogram;
}

namespace {

// The squared distance as FLANN's L2_Simple computes it for PCL's kd-tree (float, x then y then
// z, query minus point), so the radius searches below keep exactly the points PCL's did.
inline float FlannSquaredDistance(const Eigen::Vector3f& q, const Eigen::Vector3f& p) {
  float result = 0;
  for (int a = 0; a < 3; ++a) {
    const float d = q[a] - p[a];
    result += d * d;
  }
  return result;
}

// Calls f(index, squared distance) for every point with FlannSquaredDistance(q, p) < r2, the
// kd-tree's strict test. The grid's own test (<= radius^2, its rounding) is only a prefilter
// with a slightly larger radius.
template <typename F>
void ForEachStrictlyWithin(const preprocess_internal::NeighbourGrid& grid,
                           const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& q,
                           double radius, float r2, F&& f) {
  grid.ForEachWithin(q, static_cast<float>(radius * (1 + 1e-5)), [&](uint32_t i, float) {
    const float d2 = FlannSquaredDistance(q, points[i]);
    if (d2 < r2) f(i, d2);
  });
}

// PCL's NormalEstimation at point k over `radius`: the plane of the covariance of every point
// within it (PCL accumulates in float about the first neighbour, here in double about the
// query: the same matrix up to float rounding), oriented towards `viewpoint`. False where
// fewer than 3 points are in reach (PCL's NaN normal).
bool EstimateNormal(const preprocess_internal::NeighbourGrid& grid,
                    const std::vector<Eigen::Vector3f>& points, size_t k, double radius, float r2,
                    const Eigen::Vector3f& viewpoint, Eigen::Vector3f* normal) {
  const Eigen::Vector3f& q = points[k];
  double n = 0, sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  ForEachStrictlyWithin(grid, points, q, radius, r2, [&](uint32_t i, float) {
    const double x = static_cast<double>(points[i].x()) - q.x(),
                 y = static_cast<double>(points[i].y()) - q.y(),
                 z = static_cast<double>(points[i].z()) - q.z();
    n += 1;
    sx += x;
    sy += y;
    sz += z;
    xx += x * x;
    xy += x * y;
    xz += x * z;
    yy += y * y;
    yz += y * z;
    zz += z * z;
  });
  if (n < 3) return false;
  const double mx = sx / n, my = sy / n, mz = sz / n;
  Eigen::Matrix3f covariance;
  covariance(0, 0) = static_cast<float>(xx / n - mx * mx);
  covariance(0, 1) = covariance(1, 0) = static_cast<float>(xy / n - mx * my);
  covariance(0, 2) = covariance(2, 0) = static_cast<float>(xz / n - mx * mz);
  covariance(1, 1) = static_cast<float>(yy / n - my * my);
  covariance(1, 2) = covariance(2, 1) = static_cast<float>(yz / n - my * mz);
  covariance(2, 2) = static_cast<float>(zz / n - mz * mz);
  float nx, ny, nz, curvature;
  // PCL's own solver, so degenerate neighbourhoods get the direction PCL would give.
  pcl::solvePlaneParameters(covariance, nx, ny, nz, curvature);
  *normal = Eigen::Vector3f(nx, ny, nz);
  if ((viewpoint - q).dot(*normal) < 0) *normal = -*normal;
  return true;
}

// PCL's computeRSD (the overload RSDEstimation calls): the normal angles of the neighbours
// against the first (nearest) one, binned by their distance to the query, fitted by a line
// through the origin for the smallest and largest angle per bin.
pcl::PrincipalRadiiRSD RsdRadii(const std::pair<float, uint32_t>* neighbours, size_t count,
                                size_t first, const std::vector<Eigen::Vector3f>& normals,
                                double max_dist, int subdivisions, double plane_radius) {
  pcl::PrincipalRadiiRSD radii;
  if (count < 2) {
    radii.r_min = radii.r_max = 0;
    return radii;
  }
  std::vector<double> lo(static_cast<size_t>(subdivisions), std::numeric_limits<double>::max());
  std::vector<double> hi(static_cast<size_t>(subdivisions), std::numeric_limits<double>::lowest());
  lo[0] = hi[0] = 0;
  const Eigen::Vector3f& reference = normals[neighbours[first].second];
  for (size_t j = 0; j < count; ++j) {
    if (j == first) continue;
    const Eigen::Vector3f& other = normals[neighbours[j].second];
    // In float, as PCL's sum of float products.
    const float product =
        other.x() * reference.x() + other.y() * reference.y() + other.z() * reference.z();
    const double cosine = std::clamp(static_cast<double>(product), -1.0, 1.0);
    double angle = std::acos(cosine);
    if (angle > M_PI / 2) angle = M_PI - angle;  // lines, not directions
    const double dist = std::sqrt(static_cast<double>(neighbours[j].first));
    if (dist > max_dist) continue;
    // dist == max_dist would index one past the last bin (PCL's own flaw): the last bin.
    const int bin =
        std::min(static_cast<int>(std::floor(subdivisions * dist / max_dist)), subdivisions - 1);
    lo[bin] = std::min(lo[bin], angle);
    hi[bin] = std::max(hi[bin], angle);
  }
  double min_aa = 0, min_ad = 0, max_aa = 0, max_ad = 0;
  for (int d = 0; d < subdivisions; ++d) {
    if (!(hi[d] >= 0)) continue;
    const double f = (d + 0.5) * max_dist / subdivisions;
    min_aa += lo[d] * lo[d];
    min_ad += lo[d] * f;
    max_aa += hi[d] * hi[d];
    max_ad += hi[d] * f;
  }
  float min_radius = min_aa == 0.0f ? static_cast<float>(plane_radius)
                                    : static_cast<float>(std::min(min_ad / min_aa, plane_radius));
  float max_radius = max_aa == 0.0f ? static_cast<float>(plane_radius)
                                    : static_cast<float>(std::min(max_ad / max_aa, plane_radius));
  // PCL's correction of the estimate's systematic error (for 5 subdivisions).
  min_radius *= 1.1f;
  max_radius *= 0.9f;
  radii.r_min = std::min(min_radius, max_radius);
  radii.r_max = min_radius < max_radius ? max_radius : min_radius;
  return radii;
}

}  // namespace

std::vector<int8_t> ClassifySurfaces(const VoxelGrid& grid,
                                     const std::vector<Eigen::Vector3f>& normals,
                                     const Eigen::Vector3f& viewpoint, double normal_radius,
                                     int subdivisions, double plane_radius) {
  const std::vector<Eigen::Vector3f>& points = grid.xyz;
  const size_t n = points.size();
  if (normal_radius <= 0 && normals.size() != n)
    throw std::invalid_argument("ClassifySurfaces: normals missing");
  if (grid.size() == 0) return {};
  // PCL's NormalEstimation and RSDEstimation (sorted kd-tree) computed over an exact grid
  // search instead of the kd-tree: the same neighbours (FLANN's strict float test), PCL's
  // formulas, several times less time (the kd-tree enters an OpenMP region per query). Cells
  // of the RSD radius (1 cm): measured as fast as 5 or 3.3 mm for the 2 cm normal queries.
  const double rsd_radius =
      descriptors_internal::SafeRsdRadius(std::max(0.01, grid.leaf * std::sqrt(3.0) / 2));
  const preprocess_internal::NeighbourGrid search(points, static_cast<float>(rsd_radius));
  const float rsd_r2 = static_cast<float>(rsd_radius * rsd_radius);

  // RSD's neighbourhoods first: the normals are needed only at the points they hold.
  std::vector<uint32_t> start(grid.size() + 1, 0);
  std::vector<uint32_t> first(grid.size(), 0);
  std::vector<std::pair<float, uint32_t>> found;
  found.reserve(n * 4);
  for (size_t v = 0; v < grid.size(); ++v) {
    start[v] = static_cast<uint32_t>(found.size());
    ForEachStrictlyWithin(search, points, grid.centroids[v], rsd_radius, rsd_r2,
                          [&](uint32_t i, float d2) { found.emplace_back(d2, i); });
    // The sorted kd-tree's first neighbour: the nearest (ties to the lower index).
    const auto begin = found.begin() + start[v];
    first[v] = static_cast<uint32_t>(std::min_element(begin, found.end()) - begin);
  }
  start[grid.size()] = static_cast<uint32_t>(found.size());

  std::vector<Eigen::Vector3f> used_normals;
  if (normal_radius > 0) {
    used_normals.assign(n, Eigen::Vector3f::Zero());
    std::vector<uint8_t> needed(n, 0);
    for (const auto& entry : found) needed[entry.second] = 1;
    const Eigen::Vector3f vp = viewpoint - grid.origin.cast<float>();
    const float normal_r2 = static_cast<float>(normal_radius * normal_radius);
    for (size_t k = 0; k < n; ++k) {
      if (!needed[k]) continue;
      // A point with fewer than 3 neighbours gets no plane: keep the observation's normal, or
      // a zero one (RSD then sees a right angle to it: such a point is noise anyway).
      if (!EstimateNormal(search, points, k, normal_radius, normal_r2, vp, &used_normals[k]))
        used_normals[k] = k < normals.size() ? normals[k] : Eigen::Vector3f::Zero();
    }
  }
  const std::vector<Eigen::Vector3f>& surface_normals = normal_radius > 0 ? used_normals : normals;

  std::vector<int8_t> classes(grid.size());
  for (size_t v = 0; v < grid.size(); ++v) {
    const pcl::PrincipalRadiiRSD radii =
        RsdRadii(found.data() + start[v], start[v + 1] - start[v], first[v], surface_normals,
                 rsd_radius, subdivisions, plane_radius);
    classes[v] = ClassifyRadii(radii.r_min, radii.r_max);
  }
  return classes;
}

std::vector<int8_t> ObservationClasses(std::string_view descriptor, const Observation& observation,
                                       const VoxelGrid& grid, double normal_radius,
                                       int subdivisions, double plane_radius) {
  std::vector<Eigen::Vector3f> normals;
  if (observation.points.has_normals()) {
    normals.reserve(grid.order.size());
    for (uint32_t i : grid.order) normals.push_back(observation.points.normals[i]);
  }
  try {
    return ClassifySurfaces(grid, normals, observation.points.viewpoint, normal_radius,
                            subdivisions, plane_radius);
  } catch (const std::exception& e) {
    descriptors_internal::Fail(descriptor, observation, e.what());
  }
}

}  // namespace vosch_internal

namespace {

class Grsd2Descriptor : public Descriptor {
 public:
  explicit Grsd2Descriptor(const Grsd2Options& options) : options_(options) {
    descriptors_internal::QuietPclWarnings();
  }
  std::string_view name() const override { return "grsd2"; }
  size_t dimension() const override { return 20; }
  // Raw transition counts whose bins differ by orders of magnitude (free-space transitions
  // dominate): chi-squared weighs each bin's difference by its size, so the rare transitions
  // that tell shapes apart still count. The paper classifies with LSM and SVM after bin-wise
  // scaling (src/match/classifier.h); this is the nearest-neighbour baseline's distance.
  DistanceType default_distance() const override { return DistanceType::kChiSquare; }
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "grsd2";
    return json;
  }
  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, options_.normal_radius == 0);
    Signature signature;
    const vosch_internal::VoxelGrid grid =
        vosch_internal::ObservationGrid(name(), observation, options_.voxel_size);
    signature.histograms.push_back(vosch_internal::Grsd2Histogram(
        grid, vosch_internal::ObservationClasses(name(), observation, grid, options_.normal_radius,
                                                 options_.subdivisions, options_.plane_radius)));
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  Grsd2Options options_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateGrsd2(const Grsd2Options& options) {
  options.Check();
  return std::make_unique<Grsd2Descriptor>(options);
}

}  // namespace evalrun
