#include "preprocess/mls.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/search.h>
#include <pcl/surface/mls.h>

#include "preprocess/neighbour_grid.h"
#include "preprocess/normals.h"
#include "util/error.h"

namespace evalrun {

namespace {

using preprocess_internal::Neighbour;
using preprocess_internal::NeighbourGrid;

// PCL's search interface over NeighbourGrid: MLS queries every point's neighbourhood, and the
// kd-tree's per-query OpenMP region would cost more than the fits (neighbour_grid.h).
class GridSearch : public pcl::search::Search<pcl::PointXYZ> {
 public:
  explicit GridSearch(float cell_size) : Search("NeighbourGrid", true), cell_size_(cell_size) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const IndicesConstPtr& indices = IndicesConstPtr()) override {
    EVALRUN_CHECK(indices == nullptr || indices->empty(), "GridSearch takes whole clouds");
    input_ = cloud;
    indices_ = indices;
    points_.resize(cloud->size());
    for (size_t i = 0; i < cloud->size(); ++i) points_[i] = (*cloud)[i].getVector3fMap();
    grid_ = std::make_unique<NeighbourGrid>(points_, cell_size_);
  }

  int nearestKSearch(const pcl::PointXYZ& point, int k, pcl::Indices& indices,
                     std::vector<float>& squared_distances) const override {
    grid_->Nearest(point.getVector3fMap(), static_cast<size_t>(std::max(k, 0)), &found_);
    return Emit(0, indices, squared_distances);
  }

  int radiusSearch(const pcl::PointXYZ& point, double radius, pcl::Indices& indices,
                   std::vector<float>& squared_distances, unsigned int max_nn = 0) const override {
    found_.clear();
    grid_->ForEachWithin(point.getVector3fMap(), static_cast<float>(radius),
                         [&](uint32_t i, float d2) {
                           found_.push_back({d2, i});
                         });
    std::sort(found_.begin(), found_.end());  // nearest first; a fixed order either way
    return Emit(max_nn, indices, squared_distances);
  }

 private:
  int Emit(unsigned int max_nn, pcl::Indices& indices, std::vector<float>& d2) const {
    const size_t n = max_nn > 0 ? std::min<size_t>(max_nn, found_.size()) : found_.size();
    indices.resize(n);
    d2.resize(n);
    for (size_t i = 0; i < n; ++i) {
      indices[i] = static_cast<pcl::index_t>(found_[i].index);
      d2[i] = found_[i].squared_distance;
    }
    return static_cast<int>(n);
  }

  float cell_size_;
  std::vector<Eigen::Vector3f> points_;
  std::unique_ptr<NeighbourGrid> grid_;
  mutable std::vector<Neighbour> found_;  // scratch; one MLS run uses it from one thread
};

}  // namespace

double MedianPointSpacing(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 2) return 0;
  for (const Eigen::Vector3f& p : points) {
    EVALRUN_CHECK(p.allFinite(), "MedianPointSpacing needs finite points");
  }
  const NeighbourGrid grid(points, NeighbourGrid::CellSizeForKnn(points, 2));
  std::vector<double> nearest(points.size());
  std::vector<Neighbour> found;
  for (size_t i = 0; i < points.size(); ++i) {
    // The first hit is the point itself (or a duplicate at distance 0).
    grid.Nearest(points[i], 2, &found);
    nearest[i] = found.size() == 2 ? std::sqrt(static_cast<double>(found[1].squared_distance)) : 0;
  }
  const auto middle = nearest.begin() + nearest.size() / 2;
  std::nth_element(nearest.begin(), middle, nearest.end());
  return *middle;
}

PointSet UpsampleMls(const PointSet& points, const MlsOptions& options, MlsStats* stats) {
  MlsStats local;
  local.input_points = points.size();
  local.output_points = points.size();
  if (!options.enabled || points.size() < 3) {
    if (stats != nullptr) *stats = local;
    return points;
  }
  local.spacing_before = MedianPointSpacing(points.xyz);
  if (local.spacing_before <= options.min_spacing) {
    if (stats != nullptr) *stats = local;
    return points;
  }

  // Plain XYZ in and XYZ + normal out: PCL copies every input field the output type lacks by
  // comparing field names per new point, which with colours took a fifth of the time. Colours
  // come from each new point's source point instead.
  using In = pcl::PointXYZ;
  using Out = pcl::PointNormal;
  pcl::PointCloud<In>::Ptr input(new pcl::PointCloud<In>);
  input->resize(points.size());
  const bool has_rgb = points.rgb.size() == points.size();
  for (size_t i = 0; i < points.size(); ++i) {
    EVALRUN_CHECK(points.xyz[i].allFinite(), "UpsampleMls needs finite points");
    (*input)[i].getVector3fMap() = points.xyz[i];
  }
  pcl::MovingLeastSquares<In, Out> mls;
  mls.setInputCloud(input);
  mls.setSearchMethod(std::make_shared<GridSearch>(static_cast<float>(options.search_radius)));
  mls.setSearchRadius(options.search_radius);
  mls.setPolynomialOrder(options.polynomial_order);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(1);  // one trial per thread already; and a fixed output order
  if (options.method == MlsOptions::Method::kSampleLocalPlane) {
    mls.setUpsamplingMethod(pcl::MovingLeastSquares<In, Out>::SAMPLE_LOCAL_PLANE);
    mls.setUpsamplingRadius(options.upsampling_radius);
    mls.setUpsamplingStepSize(options.step_size);
  } else {
    mls.setUpsamplingMethod(pcl::MovingLeastSquares<In, Out>::VOXEL_GRID_DILATION);
    mls.setDilationVoxelSize(static_cast<float>(options.dilation_voxel_size));
    mls.setDilationIterations(options.dilation_iterations);
  }
  pcl::PointCloud<Out> output;
  mls.process(output);
  const pcl::PointIndicesPtr sources = mls.getCorrespondingIndices();
  EVALRUN_CHECK(!has_rgb || (sources != nullptr && sources->indices.size() == output.size()),
                "MLS returned no source point per new point");

  PointSet out;
  out.viewpoint = points.viewpoint;
  out.xyz.reserve(output.size());
  if (has_rgb) out.rgb.reserve(output.size());
  out.normals.reserve(output.size());
  for (size_t i = 0; i < output.size(); ++i) {
    const Out& p = output[i];
    const Eigen::Vector3f xyz = p.getVector3fMap();
    const Eigen::Vector3f n = p.getNormalVector3fMap();
    // Too few neighbours for a fit leave NaN or zero normals.
    if (!xyz.allFinite() || !n.allFinite() || !(n.squaredNorm() > 0.5f)) continue;
    out.xyz.push_back(xyz);
    if (has_rgb) out.rgb.push_back(points.rgb[sources->indices[i]]);
    out.normals.push_back(n.normalized());
  }
  OrientNormalsTowards(out.viewpoint, &out);
  local.applied = true;
  local.output_points = out.size();
  if (stats != nullptr) *stats = local;
  return out;
}

}  // namespace evalrun
