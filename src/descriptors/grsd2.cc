#include "descriptors/grsd2.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <pcl/features/normal_3d.h>
#include <pcl/features/rsd.h>

#include "descriptors/descriptor_common.h"
#include "descriptors/pcl_conversion.h"
#include "descriptors/voxel_grid.h"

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

std::vector<int8_t> ClassifySurfaces(const VoxelGrid& grid,
                                     const std::vector<Eigen::Vector3f>& normals,
                                     const Eigen::Vector3f& viewpoint, double normal_radius,
                                     int subdivisions, double plane_radius) {
  using descriptors_internal::PclNormals;
  using descriptors_internal::PclXyz;
  descriptors_internal::QuietPclWarnings();
  const size_t n = grid.xyz.size();
  PclXyz::Ptr cloud(new PclXyz);
  cloud->resize(n);
  cloud->is_dense = true;
  for (size_t k = 0; k < n; ++k)
    (*cloud)[k] = pcl::PointXYZ(grid.xyz[k].x(), grid.xyz[k].y(), grid.xyz[k].z());
  // Sorted: RSD measures every neighbour's normal angle against the first neighbour returned,
  // which then is the point nearest the voxel centroid instead of an arbitrary one.
  const auto tree = descriptors_internal::MakeTree(cloud, /*sorted=*/true);

  PclNormals::Ptr cloud_normals(new PclNormals);
  if (normal_radius > 0) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
    estimation.setInputCloud(cloud);
    // Unsorted: the covariance does not need neighbours in order, and sorting ~700 of them
    // per point at 2 cm costs more than the search.
    estimation.setSearchMethod(descriptors_internal::MakeTree(cloud, /*sorted=*/false));
    estimation.setRadiusSearch(normal_radius);
    const Eigen::Vector3f vp = viewpoint - grid.origin.cast<float>();
    estimation.setViewPoint(vp.x(), vp.y(), vp.z());
    estimation.compute(*cloud_normals);
    // A point with fewer than 3 neighbours gets no plane: keep the observation's normal, or a
    // zero one (RSD then sees a right angle to it: such a point is noise anyway).
    for (size_t k = 0; k < n; ++k) {
      pcl::Normal& normal = (*cloud_normals)[k];
      if (std::isfinite(normal.normal_x) && std::isfinite(normal.normal_y) &&
          std::isfinite(normal.normal_z))
        continue;
      const Eigen::Vector3f fallback = k < normals.size() ? normals[k] : Eigen::Vector3f::Zero();
      normal = pcl::Normal(fallback.x(), fallback.y(), fallback.z());
    }
  } else {
    if (normals.size() != n) throw std::invalid_argument("ClassifySurfaces: normals missing");
    cloud_normals->resize(n);
    for (size_t k = 0; k < n; ++k)
      (*cloud_normals)[k] = pcl::Normal(normals[k].x(), normals[k].y(), normals[k].z());
  }

  PclXyz::Ptr centroids(new PclXyz);
  centroids->resize(grid.size());
  for (size_t v = 0; v < grid.size(); ++v) {
    const Eigen::Vector3f& c = grid.centroids[v];
    (*centroids)[v] = pcl::PointXYZ(c.x(), c.y(), c.z());
  }
  pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> rsd;
  rsd.setInputCloud(centroids);
  rsd.setSearchSurface(cloud);
  rsd.setInputNormals(cloud_normals);
  rsd.setSearchMethod(tree);
  // Every point of a voxel lies within voxel * sqrt(3) / 2 of its centroid in the rms sense,
  // so the nearest one is found; the paper's 1 cm is the floor.
  rsd.setRadiusSearch(
      descriptors_internal::SafeRsdRadius(std::max(0.01, grid.leaf * std::sqrt(3.0) / 2)));
  rsd.setNrSubdivisions(subdivisions);
  rsd.setPlaneRadius(plane_radius);
  pcl::PointCloud<pcl::PrincipalRadiiRSD> radii;
  rsd.compute(radii);
  if (radii.size() != grid.size()) throw std::runtime_error("PCL's RSD gave no radii");
  std::vector<int8_t> classes(grid.size());
  for (size_t v = 0; v < grid.size(); ++v)
    classes[v] = ClassifyRadii(radii[v].r_min, radii[v].r_max);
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
  std::string_view default_distance() const override { return "chi2"; }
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
