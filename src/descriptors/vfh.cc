#include "descriptors/vfh.h"

#include <pcl/features/vfh.h>

#include "descriptors/descriptor_common.h"
#include "descriptors/pcl_conversion.h"

namespace evalrun {
namespace {

class VfhDescriptor : public Descriptor {
 public:
  explicit VfhDescriptor(const VfhOptions& options) : options_(options) {
    descriptors_internal::QuietPclWarnings();
  }
  std::string_view name() const override { return "vfh"; }
  size_t dimension() const override { return 308; }
  DistanceType default_distance() const override { return DistanceType::kL1; }  // PCL's framework
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "vfh";
    return json;
  }

  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, true);
    // Points relative to the viewpoint, which PCL then takes as its origin.
    descriptors_internal::PclCloud cloud = descriptors_internal::ToPclCloud(
        observation.points, observation.points.viewpoint.cast<double>(), true);
    pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
    vfh.setSearchMethod(descriptors_internal::MakeTree(cloud.xyz));
    vfh.setInputCloud(cloud.xyz);
    vfh.setInputNormals(cloud.normals);
    vfh.setViewPoint(0, 0, 0);
    vfh.setNormalizeBins(options_.normalize_bins);
    vfh.setNormalizeDistance(options_.normalize_distance);
    vfh.setFillSizeComponent(options_.size_component);
    pcl::PointCloud<pcl::VFHSignature308> output;
    vfh.compute(output);
    if (output.size() != 1)
      descriptors_internal::Fail(name(), observation, "PCL's VFHEstimation gave no histogram");
    Signature signature;
    signature.histograms.emplace_back(std::begin(output[0].histogram),
                                      std::end(output[0].histogram));
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  VfhOptions options_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateVfh(const VfhOptions& options) {
  options.Check();
  return std::make_unique<VfhDescriptor>(options);
}

}  // namespace evalrun
