#include "descriptors/grsd.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include <pcl/common/common.h>
#include <pcl/features/grsd.h>
#include <pcl/features/rsd.h>
#include <pcl/filters/voxel_grid.h>

#include "descriptors/descriptor_common.h"
#include "descriptors/pcl_conversion.h"

namespace evalrun {
namespace {

using descriptors_internal::Fail;

class GrsdDescriptor : public Descriptor {
 public:
  explicit GrsdDescriptor(const GrsdOptions& options)
      : options_(options), rsd_radius_(descriptors_internal::SafeRsdRadius(options.radius)) {
    descriptors_internal::QuietPclWarnings();
  }
  std::string_view name() const override { return "grsd"; }
  size_t dimension() const override { return 21; }
  // Raw transition counts whose bins differ by orders of magnitude (free-space transitions
  // dominate): chi-squared weighs each bin's difference by its size, so the rare surface-type
  // transitions that tell shapes apart still count. (The GRSD papers classify with SVMs and
  // subspaces, not nearest neighbours, so they name no distance.)
  DistanceType default_distance() const override { return DistanceType::kChiSquare; }
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "grsd";
    return json;
  }

  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, true);
    const double leaf = options_.radius;
    const Eigen::Vector3d origin =
        descriptors_internal::Centroid(observation.points) - Eigen::Vector3d::Constant(leaf / 2);
    descriptors_internal::PclCloud cloud =
        descriptors_internal::ToPclCloud(observation.points, origin, true);

    // PCL's VoxelGrid gives up (leaving no leaf layout to look neighbours up in) past 2^31
    // cells.
    Eigen::Vector4f min_p, max_p;
    pcl::getMinMax3D(*cloud.xyz, min_p, max_p);
    double cells = 1;
    for (int i = 0; i < 3; ++i) cells *= std::floor((max_p[i] - min_p[i]) / leaf) + 1;
    if (cells > static_cast<double>(std::numeric_limits<int32_t>::max()) / 2)
      Fail(name(), observation, "the cloud spans too many voxels for the radius");

    // PCL's GRSDEstimation::computeFeature, step by step, with one change: RSD measures normal
    // angles against the first neighbour its radius search returns, which with PCL's default
    // unsorted kd-tree is an arbitrary point of the neighbourhood that shifts with float
    // rounding (a translated sphere re-typed a quarter of its voxels); a sorted search makes it
    // the point nearest the voxel centroid.
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setLeafSize(static_cast<float>(rsd_radius_), static_cast<float>(rsd_radius_),
                     static_cast<float>(rsd_radius_));
    grid.setInputCloud(cloud.xyz);
    grid.setSaveLeafLayout(true);
    descriptors_internal::PclXyz::Ptr voxels(new descriptors_internal::PclXyz);
    grid.filter(*voxels);  // one centroid per occupied voxel

    pcl::RSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::PrincipalRadiiRSD> rsd;
    rsd.setInputCloud(voxels);
    rsd.setSearchSurface(cloud.xyz);
    rsd.setInputNormals(cloud.normals);
    rsd.setSearchMethod(descriptors_internal::MakeTree(cloud.xyz, /*sorted=*/true));
    rsd.setRadiusSearch(rsd_radius_);
    rsd.setNrSubdivisions(options_.subdivisions);
    rsd.setPlaneRadius(options_.plane_radius);
    pcl::PointCloud<pcl::PrincipalRadiiRSD> radii;
    rsd.compute(radii);
    if (radii.size() != voxels->size()) Fail(name(), observation, "PCL's RSD gave no radii");

    // Surface types 0..4 (noise/corner, plane, cylinder, sphere, edge); 5 is empty space.
    constexpr int kEmpty = 5;
    std::vector<int> types(voxels->size());
    for (size_t i = 0; i < radii.size(); ++i) {
      types[i] =
          pcl::GRSDEstimation<pcl::PointXYZ, pcl::Normal, pcl::GRSDSignature21>::getSimpleType(
              radii[i].r_min, radii[i].r_max);
    }
    Eigen::Matrix<int, 6, 6> transitions = Eigen::Matrix<int, 6, 6>::Zero();
    const Eigen::MatrixXi all_neighbours = pcl::getAllNeighborCellIndices();
    for (size_t i = 0; i < voxels->size(); ++i) {
      for (int neighbour : grid.getNeighborCentroidIndices((*voxels)[i], all_neighbours))
        ++transitions(types[i], neighbour < 0 ? kEmpty : types[neighbour]);
    }
    Signature signature;
    std::vector<float>& histogram = signature.histograms.emplace_back();
    histogram.reserve(21);
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j)
        histogram.push_back(static_cast<float>(transitions(i, j) + transitions(j, i)));
    }
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  GrsdOptions options_;
  double rsd_radius_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateGrsd(const GrsdOptions& options) {
  options.Check();
  return std::make_unique<GrsdDescriptor>(options);
}

}  // namespace evalrun
