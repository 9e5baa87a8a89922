#include "descriptors/ourcvfh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <pcl/common/centroid.h>
#include <pcl/common/common.h>
#include <pcl/common/io.h>
#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/our_cvfh.h>
#include <pcl/features/vfh.h>
#include <pcl/search/kdtree.h>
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

using PclOurCvfh = pcl::OURCVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308>;
using SmoothCloud = pcl::PointCloud<pcl::PointNormal>;
using SmoothTree = pcl::search::KdTree<pcl::PointNormal>;

// Why the descriptor does not simply call pcl::OURCVFHEstimation::compute: PCL 1.13 refines each
// smooth region to the points whose normal is within refine_clusters x eps_angle of the region's
// mean normal, and on a curved region (a sphere cap, say) that can leave a single point. SGURF
// weights each point by (largest distance to the centroid - its own distance), zero for every
// point of a one-point region (and of any region whose points are all equally far from their
// centroid): the weighted scatter matrix is 0/0, Eigen's JacobiSVD rejects it and leaves its V
// uninitialised, and the frame is whatever the heap held. When that is NaN, the shape part's bin
// index std::ceil(NaN) converted to int is INT_MIN and Eigen's index assertion aborts the process
// (Debian builds PCL with assertions on); otherwise the histogram is silently garbage.
//
// GuardedOurCvfh therefore runs OUR-CVFH from PCL's own public parts (curvature filter, normal
// estimation, SGURF, VFH, computeRFAndShapeDistribution). Only the region growing, the
// refinement and the scatter check are redone here, because PCL keeps them private or inline;
// they use PCL's float arithmetic and order of operations, so the regions are PCL's bit for bit
// (ourcvfh_test.cc compares the result with PCL's estimator). A region whose SGURF is undefined
// is dropped, the treatment PCL gives a region that refinement empties, rather than failing the
// trial: the other regions still describe the view, and with none left the result is PCL's
// no-region VFH (one histogram, frame invalid). Every region PCL computes a defined frame for
// keeps PCL's values.
struct OurCvfhSettings {
  float eps_angle = 0;
  float curvature_threshold = 0;
  float cluster_tolerance = 0;
  float radius_normals = 0;
  float refine_clusters = 0;
  float axis_ratio = 0;
  float min_axis_value = 0;
  size_t min_points = 0;
  bool normalize_bins = false;
};

// What PCL's compute() and its getters return.
struct OurCvfhResult {
  pcl::PointCloud<pcl::VFHSignature308> histograms;
  Matrix4fVector transforms;  // per histogram: frame_from_cam
  std::vector<bool> valid;    // per histogram: false for the no-region VFH
  Vector3fVector centroids;   // per region; the cloud's centroid without one
};

// A smooth region after refinement.
struct SmoothRegion {
  pcl::PointIndices points;  // into the input cloud
  Eigen::Vector3f centroid;  // mean of the refined points
  Eigen::Vector3f normal;    // their mean re-estimated normal, unit length
};

// Mean of the normals (w = 0) of `indices`, normalised; in float, summed in index order.
Eigen::Vector4f MeanNormal(const SmoothCloud& cloud, const pcl::Indices& indices) {
  Eigen::Vector4f mean = Eigen::Vector4f::Zero();
  for (const pcl::index_t i : indices) mean += cloud[i].getNormalVector4fMap();
  mean /= static_cast<float>(indices.size());
  mean.normalize();
  return mean;
}

Eigen::Vector4f MeanPosition(const SmoothCloud& cloud, const pcl::Indices& indices) {
  Eigen::Vector4f mean = Eigen::Vector4f::Zero();
  for (const pcl::index_t i : indices) mean += cloud[i].getVector4fMap();
  mean /= static_cast<float>(indices.size());
  return mean;
}

// Smooth region growing with OUR-CVFH's rule: a point joins when it lies within `tolerance` of a
// region point and the two normals differ by less than `eps_angle` (the cosine taken in float,
// the angle in double). Like PCL, each radius search's first result is taken to be the query
// point and not examined, which an unsorted search does not promise; regions smaller than
// `min_points` are discarded. Indices in each region are sorted.
std::vector<pcl::Indices> GrowSmoothRegions(const SmoothCloud& cloud, const SmoothTree& tree,
                                            float tolerance, double eps_angle, size_t min_points) {
  std::vector<pcl::Indices> regions;
  std::vector<bool> taken(cloud.size(), false);
  pcl::Indices neighbours;
  std::vector<float> squared_distances;
  for (size_t seed = 0; seed < cloud.size(); ++seed) {
    if (taken[seed]) continue;
    taken[seed] = true;
    pcl::Indices region{static_cast<pcl::index_t>(seed)};
    for (size_t next = 0; next < region.size(); ++next) {
      const pcl::index_t from = region[next];
      if (tree.radiusSearch(from, tolerance, neighbours, squared_distances) == 0) continue;
      const float* a = cloud[from].normal;
      for (size_t k = 1; k < neighbours.size(); ++k) {
        const pcl::index_t to = neighbours[k];
        if (taken[to]) continue;
        const float* b = cloud[to].normal;
        const float cosine = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        if (std::acos(static_cast<double>(cosine)) < eps_angle) {
          taken[to] = true;
          region.push_back(to);
        }
      }
    }
    if (region.size() < min_points ||
        region.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
      continue;
    std::sort(region.begin(), region.end());
    regions.push_back(std::move(region));
  }
  return regions;
}

class GuardedOurCvfh : public PclOurCvfh {
 public:
  GuardedOurCvfh(const OurCvfhSettings& settings, const descriptors_internal::PclCloud& cloud,
                 const descriptors_internal::PclTree::Ptr& tree)
      : settings_(settings), xyz_(cloud.xyz), point_normals_(cloud.normals), xyz_tree_(tree) {
    // What SGURF and the shape part read from the base class.
    setNormalizeBins(settings.normalize_bins);
    setAxisRatio(settings.axis_ratio);
    setMinAxisValue(settings.min_axis_value);
  }

  // OUR-CVFH of the cloud; call once per object (computeRFAndShapeDistribution appends to
  // PCL's transform list).
  OurCvfhResult Run() {
    pcl::IndicesPtr all(new pcl::Indices(xyz_->size()));
    std::iota(all->begin(), all->end(), 0);
    PointInTPtr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::copyPointCloud(*xyz_, *all, *cloud);

    std::vector<SmoothRegion> regions = SmoothRegions(*all);
    regions.erase(std::remove_if(regions.begin(), regions.end(),
                                 [&](SmoothRegion& r) { return !ShapeIsDefined(r, cloud); }),
                  regions.end());

    pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
    vfh.setInputCloud(xyz_);
    vfh.setInputNormals(point_normals_);
    vfh.setIndices(all);
    vfh.setSearchMethod(xyz_tree_);
    vfh.setUseGivenNormal(true);
    vfh.setUseGivenCentroid(true);
    vfh.setNormalizeBins(settings_.normalize_bins);

    OurCvfhResult result;
    if (regions.empty()) {
      // PCL's fallback: a VFH of the whole cloud about its centroid and mean normal.
      Eigen::Vector4f centroid;
      pcl::compute3DCentroid(*xyz_, centroid);
      const Eigen::Vector3f centroid3 = centroid.head<3>();
      vfh.setCentroidToUse(centroid3);
      vfh.setUseGivenNormal(false);
      vfh.compute(result.histograms);
      result.transforms.push_back(Eigen::Matrix4f::Identity());
      result.valid.push_back(false);
      result.centroids.push_back(centroid3);
      return result;
    }

    centroids_dominant_orientations_.clear();
    dominant_normals_.clear();
    clusters_.clear();
    for (const SmoothRegion& r : regions) {
      centroids_dominant_orientations_.push_back(r.centroid);
      dominant_normals_.push_back(r.normal);
      clusters_.push_back(r.points);
    }
    // The VFH part per region (its viewpoint, angle and distance bins), then PCL replaces the
    // distance bins with the shape distribution in each of the region's SGURFs.
    result.histograms.resize(regions.size());
    for (size_t i = 0; i < regions.size(); ++i) {
      vfh.setNormalToUse(dominant_normals_[i]);
      vfh.setCentroidToUse(centroids_dominant_orientations_[i]);
      pcl::PointCloud<pcl::VFHSignature308> one;
      vfh.compute(one);
      result.histograms[i] = one[0];
    }
    computeRFAndShapeDistribution(cloud, result.histograms, clusters_);
    getTransforms(result.transforms);
    getValidTransformsVec(result.valid);
    result.centroids = centroids_dominant_orientations_;
    return result;
  }

 private:
  // PCL's steps 0 and 1: leave out points above the curvature threshold, re-estimate the rest's
  // normals over radius_normals, grow smooth regions, and keep of each the points whose normal
  // is within refine_clusters x eps_angle of the region's mean normal.
  std::vector<SmoothRegion> SmoothRegions(pcl::Indices& all) {
    pcl::Indices edge, smooth;
    filterNormalsWithHighCurvature(*point_normals_, all, edge, smooth,
                                   settings_.curvature_threshold);
    std::vector<SmoothRegion> regions;
    if (smooth.size() < settings_.min_points) return regions;

    SmoothCloud::Ptr points(new SmoothCloud);
    points->resize(smooth.size());
    for (size_t k = 0; k < smooth.size(); ++k) {
      const pcl::PointXYZ& p = (*xyz_)[smooth[k]];
      (*points)[k].x = p.x;
      (*points)[k].y = p.y;
      (*points)[k].z = p.z;
    }
    {
      SmoothTree::Ptr tree(new SmoothTree(false));
      tree->setInputCloud(points);
      pcl::NormalEstimation<pcl::PointNormal, pcl::PointNormal> estimation;
      estimation.setRadiusSearch(settings_.radius_normals);
      estimation.setSearchMethod(tree);
      estimation.setInputCloud(points);
      estimation.compute(*points);  // in place: writes the normals, keeps the positions
    }
    SmoothTree tree(false);
    tree.setInputCloud(points);
    const std::vector<pcl::Indices> grown =
        GrowSmoothRegions(*points, tree, settings_.cluster_tolerance, settings_.eps_angle,
                          static_cast<unsigned int>(settings_.min_points));

    const float max_angle = settings_.eps_angle * settings_.refine_clusters;
    for (const pcl::Indices& region : grown) {
      const Eigen::Vector4f mean_normal = MeanNormal(*points, region);
      pcl::Indices refined;
      for (const pcl::index_t i : region) {
        const float cosine = mean_normal.dot((*points)[i].getNormalVector4fMap());
        if (std::acos(static_cast<double>(cosine)) < max_angle) refined.push_back(i);
      }
      if (refined.empty()) continue;  // PCL drops these too
      SmoothRegion r;
      for (const pcl::index_t i : refined) r.points.indices.push_back(smooth[i]);
      r.normal = MeanNormal(*points, refined).head<3>();
      r.centroid = MeanPosition(*points, refined).head<3>();
      regions.push_back(std::move(r));
    }
    return regions;
  }

  // Whether PCL's shape part is defined for `region`. First the weighted scatter matrix SGURF
  // diagonalises, rebuilt with PCL's own point operations in PCL's order: when it is not finite
  // (all weights zero), Eigen's JacobiSVD refuses it and leaves its V matrix uninitialised, so
  // PCL's axes would be whatever the heap held: NaN (the abort) or finite garbage, varying from
  // run to run. Only with a finite scatter is PCL's SGURF computed and checked: every frame
  // finite, and every point at a finite distance in it, so each shape bin index is a number.
  bool ShapeIsDefined(SmoothRegion& region, PointInTPtr& cloud) {
    if (!ScatterIsFinite(region, *cloud)) return false;
    Matrix4fVector frames;
    PointInTPtr scratch(new pcl::PointCloud<pcl::PointXYZ>);
    sgurf(region.centroid, region.normal, cloud, frames, scratch, region.points);
    pcl::PointCloud<pcl::PointXYZ> in_frame;
    for (const Eigen::Matrix4f& frame : frames) {
      if (!frame.allFinite()) return false;
      pcl::transformPointCloud(*cloud, in_frame, frame);
      for (const pcl::PointXYZ& p : in_frame) {
        if (!std::isfinite(p.getVector3fMap().squaredNorm())) return false;
      }
    }
    return !frames.empty();
  }

  // SGURF's scatter: the region is first turned so its centroid lies on the optical axis, then
  // each point weighted by (largest distance to the centroid - its distance), the weighted sum
  // of outer products divided by the sum of weights.
  static bool ScatterIsFinite(const SmoothRegion& region,
                              const pcl::PointCloud<pcl::PointXYZ>& cloud) {
    Eigen::Vector3f towards_viewpoint = -region.centroid;
    towards_viewpoint.normalize();
    Eigen::Vector3f axis = towards_viewpoint.cross(Eigen::Vector3f::UnitZ());
    const double angle = -std::asin(axis.norm());
    axis.normalize();
    const Eigen::Affine3f turn(Eigen::AngleAxisf(static_cast<float>(angle), axis));

    pcl::PointCloud<pcl::PointXYZ> points;
    pcl::copyPointCloud(cloud, region.points.indices, points);
    pcl::transformPointCloud(points, points, turn);
    const Eigen::Vector4f centre =
        turn * Eigen::Vector4f(region.centroid[0], region.centroid[1], region.centroid[2], 0);
    Eigen::Vector4f farthest;
    pcl::getMaxDistance(points, centre, farthest);
    farthest[3] = 0;
    const float radius = (farthest - centre).norm();

    Eigen::Matrix3f scatter = Eigen::Matrix3f::Zero();
    float weight_sum = 0;
    for (const pcl::PointXYZ& p : points) {
      const Eigen::Vector3f offset(p.x - centre[0], p.y - centre[1], p.z - centre[2]);
      const float weight = radius - offset.norm();
      const Eigen::Matrix3f outer = offset * offset.transpose();
      scatter += outer * weight;
      weight_sum += weight;
    }
    scatter /= weight_sum;
    return scatter.allFinite();
  }

  OurCvfhSettings settings_;
  descriptors_internal::PclXyz::Ptr xyz_;
  descriptors_internal::PclNormals::Ptr point_normals_;
  descriptors_internal::PclTree::Ptr xyz_tree_;
};

class OurCvfhDescriptor : public Descriptor {
 public:
  explicit OurCvfhDescriptor(const OurCvfhOptions& options) : options_(options) {
    descriptors_internal::QuietPclWarnings();
  }
  std::string_view name() const override { return "ourcvfh"; }
  size_t dimension() const override { return 308; }
  DistanceType default_distance() const override { return DistanceType::kL1; }  // PCL's framework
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

    OurCvfhSettings settings;
    settings.eps_angle = static_cast<float>(c.eps_angle);
    settings.curvature_threshold = static_cast<float>(c.curvature_threshold);
    settings.cluster_tolerance = static_cast<float>(c.cluster_tolerance);
    settings.radius_normals = static_cast<float>(c.cluster_normal_radius);
    settings.min_points = static_cast<size_t>(c.min_points);
    settings.normalize_bins = c.normalize_bins;
    settings.refine_clusters = static_cast<float>(options_.refine_clusters);
    settings.axis_ratio = static_cast<float>(options_.axis_ratio);
    settings.min_axis_value = static_cast<float>(options_.min_axis_value);
    // A fresh estimator per call: PCL never clears its transform list between computes.
    const OurCvfhResult result = GuardedOurCvfh(settings, cloud, tree).Run();
    const pcl::PointCloud<pcl::VFHSignature308>& output = result.histograms;
    const Matrix4fVector& transforms = result.transforms;
    const std::vector<bool>& valid = result.valid;
    const Vector3fVector& centroids = result.centroids;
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
