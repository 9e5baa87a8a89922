#include "descriptors/ourcvfh.h"

#include <pcl/features/our_cvfh.h>
#include <Eigen/Geometry>

#include "descriptors/descriptor_common.h"
#include "descriptors/pcl_conversion.h"
#include "util/error.h"

namespace evalrun {
namespace {

using Matrix4fVector = std::vector<Eigen::Matrix4f, Eigen::aligned_allocator<Eigen::Matrix4f>>;
using Vector3fVector = std::vector<Eigen::Vector3f, Eigen::aligned_allocator<Eigen::Vector3f>>;

// cam_from_frame from PCL's transform, which maps the (viewpoint-centred) cloud into the frame:
// frame_from_cam. Flips PCL's left-handed y axis so the result is a rotation.
Pose CamFromFrame(const Eigen::Matrix4f& frame_from_cam, const Eigen::Vector3d& origin) {
  const Eigen::Matrix4d m = frame_from_cam.cast<double>();
  const Eigen::Matrix3d frame_from_cam_rotation = m.topLeftCorner<3, 3>();
  Eigen::Matrix3d rotation = frame_from_cam_rotation.transpose();  // columns: frame axes
  const Eigen::Vector3d translation = -(rotation * m.topRightCorner<3, 1>());
  if (rotation.determinant() < 0) rotation.col(1) = -rotation.col(1);
  // Re-orthonormalise the float-derived matrix.
  rotation = Eigen::Quaterniond(rotation).normalized().toRotationMatrix();
  return Pose(rotation, translation + origin);
}

class OurCvfhDescriptor : public Descriptor {
 public:
  explicit OurCvfhDescriptor(const OurCvfhOptions& options) : options_(options) {
    descriptors_internal::QuietPclWarnings();
  }
  std::string_view name() const override { return "ourcvfh"; }
  size_t dimension() const override { return 308; }
  std::string_view default_distance() const override { return "l1"; }  // PCL's framework
  nlohmann::json options() const override {
    nlohmann::json json = WriteOptions(options_);
    json["type"] = "ourcvfh";
    return json;
  }

  Signature Compute(const Observation& observation) const override {
    descriptors_internal::RequirePoints(name(), observation, true);
    // Relative to the viewpoint: PCL's inner VFH always looks from the origin.
    const Eigen::Vector3d origin = observation.points.viewpoint.cast<double>();
    descriptors_internal::PclCloud cloud =
        descriptors_internal::ToPclCloud(observation.points, origin, true);
    const descriptors_internal::PclTree::Ptr tree = descriptors_internal::MakeTree(cloud.xyz);
    const CvfhOptions& c = options_.clusters;
    descriptors_internal::EstimateCurvature(*tree, c.curvature_radius, &cloud);

    // A fresh estimator per call: PCL never clears valid_transforms_ between computes.
    pcl::OURCVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> ourcvfh;
    ourcvfh.setSearchMethod(tree);
    ourcvfh.setInputCloud(cloud.xyz);
    ourcvfh.setInputNormals(cloud.normals);
    ourcvfh.setEPSAngleThreshold(static_cast<float>(c.eps_angle));
    ourcvfh.setCurvatureThreshold(static_cast<float>(c.curvature_threshold));
    ourcvfh.setClusterTolerance(static_cast<float>(c.cluster_tolerance));
    ourcvfh.setRadiusNormals(static_cast<float>(c.cluster_normal_radius));
    ourcvfh.setMinPoints(static_cast<size_t>(c.min_points));
    ourcvfh.setNormalizeBins(c.normalize_bins);
    ourcvfh.setRefineClusters(static_cast<float>(options_.refine_clusters));
    ourcvfh.setAxisRatio(static_cast<float>(options_.axis_ratio));
    ourcvfh.setMinAxisValue(static_cast<float>(options_.min_axis_value));
    pcl::PointCloud<pcl::VFHSignature308> output;
    ourcvfh.compute(output);

    Matrix4fVector transforms;
    std::vector<bool> valid;
    Vector3fVector centroids;
    ourcvfh.getTransforms(transforms);
    ourcvfh.getValidTransformsVec(valid);
    ourcvfh.getCentroidClusters(centroids);
    if (output.empty())
      descriptors_internal::Fail(name(), observation, "PCL's OURCVFHEstimation gave no histogram");
    EVALRUN_CHECK(transforms.size() == output.size() && valid.size() == output.size(),
                  "OUR-CVFH: one transform per histogram");

    Signature signature;
    for (size_t i = 0; i < output.size(); ++i) {
      signature.histograms.emplace_back(std::begin(output[i].histogram),
                                        std::end(output[i].histogram));
      if (valid[i]) {
        signature.frames.push_back(CamFromFrame(transforms[i], origin));
      } else {
        // PCL's no-cluster fallback: its only centroid is the whole cloud's.
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        if (!centroids.empty()) centroid = centroids.front().cast<double>();
        signature.frames.emplace_back(Eigen::Matrix3d::Identity(), centroid + origin);
      }
      signature.frame_valid.push_back(valid[i]);
    }
    descriptors_internal::RequireFinite(name(), observation, &signature);
    return signature;
  }

 private:
  OurCvfhOptions options_;
};

}  // namespace

std::unique_ptr<Descriptor> CreateOurCvfh(const OurCvfhOptions& options) {
  options.Check();
  return std::make_unique<OurCvfhDescriptor>(options);
}

}  // namespace evalrun
