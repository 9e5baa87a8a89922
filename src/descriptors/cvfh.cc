#include "descriptors/cvfh.h"

#include <pcl/features/cvfh.h>

#include "descriptors/descriptor_common.h"
#include "descriptors/pcl_conversion.h"

namespace evalrun {
namespace {

class CvfhDescriptor : public Descriptor {
 public:
  explicit CvfhDescriptor(const CvfhOptions& options) : options_(options) {
    descriptors_internal::QuietPclWarnings();
  }
  std::string_view name() const override { return "cvfh"; }
  size_t dimension() const override { return 308; }
  DistanceType default_distance() const override { return DistanceType::kL1; }  // PCL's framework
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "cvfh";
    return json;
  }

  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, true);
    // Relative to the viewpoint: PCL's inner VFH always looks from the origin.
    descriptors_internal::PclCloud cloud = descriptors_internal::ToPclCloud(
        observation.points, observation.points.viewpoint.cast<double>(), true);
    const descriptors_internal::PclTree::Ptr tree = descriptors_internal::MakeTree(cloud.xyz);
    descriptors_internal::EstimateCurvature(*tree, options_.curvature_radius, &cloud);

    // A fresh estimator per call: PCL never clears its dominant normals between computes.
    pcl::CVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> cvfh;
    cvfh.setSearchMethod(tree);
    cvfh.setInputCloud(cloud.xyz);
    cvfh.setInputNormals(cloud.normals);
    cvfh.setEPSAngleThreshold(static_cast<float>(options_.eps_angle));
    cvfh.setCurvatureThreshold(static_cast<float>(options_.curvature_threshold));
    cvfh.setClusterTolerance(static_cast<float>(options_.cluster_tolerance));
    cvfh.setRadiusNormals(static_cast<float>(options_.cluster_normal_radius));
    cvfh.setMinPoints(static_cast<size_t>(options_.min_points));
    cvfh.setNormalizeBins(options_.normalize_bins);
    pcl::PointCloud<pcl::VFHSignature308> output;
    cvfh.compute(output);
    if (output.empty())
      descriptors_internal::Fail(name(), observation, "PCL's CVFHEstimation gave no histogram");
    Signature signature;
    for (const pcl::VFHSignature308& h : output)
      signature.histograms.emplace_back(std::begin(h.histogram), std::end(h.histogram));
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  CvfhOptions options_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateCvfh(const CvfhOptions& options) {
  options.Check();
  return std::make_unique<CvfhDescriptor>(options);
}

}  // namespace evalrun
