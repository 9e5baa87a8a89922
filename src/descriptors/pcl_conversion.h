#pragma once

// PointSet -> PCL clouds for the PCL-based descriptors. Private to src/descriptors: only their
// .cc files include it, so PCL stays out of every public header.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Core>

#include "preprocess/point_set.h"

namespace evalrun::descriptors_internal {

using PclXyz = pcl::PointCloud<pcl::PointXYZ>;
using PclNormals = pcl::PointCloud<pcl::Normal>;
using PclTree = pcl::search::KdTree<pcl::PointXYZ>;

struct PclCloud {
  PclXyz::Ptr xyz;
  PclNormals::Ptr normals;  // empty unless asked for; curvature 0 until EstimateCurvature
};

// The points in CanonicalOrder, each minus `origin` (subtracted in double, rounded once to
// float), with their normals when `with_normals`.
PclCloud ToPclCloud(const PointSet& points, const Eigen::Vector3d& origin, bool with_normals);

// A kd-tree over `cloud`, built per call (FLANN trees are not shared between threads).
// `sorted`: radius searches return neighbours nearest first (PCL's feature default is unsorted).
PclTree::Ptr MakeTree(const PclXyz::ConstPtr& cloud, bool sorted = false);

// Sets each normal's curvature to PCL's surface variation, lambda_min / (l0 + l1 + l2) of the
// covariance of the points within `radius` (what pcl::NormalEstimation writes), leaving the
// normals themselves as given. Points with fewer than 3 neighbours get +inf: not smooth.
void EstimateCurvature(const PclTree& tree, double radius, PclCloud* cloud);

// Lowers PCL's console verbosity to errors, once per process: OUR-CVFH and CVFH warn on every
// view without a cluster or with an ambiguous frame, which would flood a run's progress output.
void QuietPclWarnings();

}  // namespace evalrun::descriptors_internal
