#include "descriptors/pcl_conversion.h"

#include <limits>
#include <mutex>

#include <pcl/common/centroid.h>
#include <pcl/common/eigen.h>
#include <pcl/console/print.h>

#include "descriptors/descriptor_common.h"

namespace evalrun::descriptors_internal {

PclCloud ToPclCloud(const PointSet& points, const Eigen::Vector3d& origin, bool with_normals) {
  const std::vector<uint32_t> order = CanonicalOrder(points);
  PclCloud cloud;
  cloud.xyz.reset(new PclXyz);
  cloud.xyz->resize(order.size());
  cloud.xyz->is_dense = true;
  for (size_t k = 0; k < order.size(); ++k) {
    const Eigen::Vector3f p = (points.xyz[order[k]].cast<double>() - origin).cast<float>();
    (*cloud.xyz)[k] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  cloud.normals.reset(new PclNormals);
  if (with_normals) {
    cloud.normals->resize(order.size());
    cloud.normals->is_dense = true;
    for (size_t k = 0; k < order.size(); ++k) {
      const Eigen::Vector3f& n = points.normals[order[k]];
      (*cloud.normals)[k] = pcl::Normal(n.x(), n.y(), n.z());
      (*cloud.normals)[k].curvature = 0.0f;
    }
  }
  return cloud;
}

PclTree::Ptr MakeTree(const PclXyz::ConstPtr& cloud, bool sorted) {
  PclTree::Ptr tree(new PclTree(sorted));
  tree->setInputCloud(cloud);
  return tree;
}

void EstimateCurvature(const PclTree& tree, double radius, PclCloud* cloud) {
  const PclXyz& xyz = *cloud->xyz;
  pcl::Indices neighbours;
  std::vector<float> squared_distances;
  Eigen::Matrix3f covariance;
  Eigen::Vector4f centroid;
  for (size_t i = 0; i < xyz.size(); ++i) {
    float curvature = std::numeric_limits<float>::infinity();
    if (tree.radiusSearch(static_cast<pcl::index_t>(i), radius, neighbours, squared_distances) >=
            3 &&
        pcl::computeMeanAndCovarianceMatrix(xyz, neighbours, covariance, centroid) >= 3) {
      Eigen::Vector3f eigenvalues;
      pcl::eigen33(covariance, eigenvalues);  // ascending
      const float sum = eigenvalues.sum();
      curvature = sum > 0 ? std::abs(eigenvalues[0] / sum) : 0.0f;
    }
    (*cloud->normals)[i].curvature = curvature;
  }
}

void QuietPclWarnings() {
  static std::once_flag once;
  std::call_once(once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ERROR); });
}

}  // namespace evalrun::descriptors_internal
