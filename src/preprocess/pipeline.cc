#include "preprocess/pipeline.h"

#include <utility>

#include "util/error.h"
#include "util/timer.h"

namespace evalrun {
namespace {

template <typename T>
void CheckNested(const char* key, const T& options) {
  try {
    options.Check();
  } catch (const OptionError& e) {
    throw OptionError(e.key().empty() ? key : std::string(key) + "." + e.key(), e.what());
  }
}

// Clears the mask at the pixels of `pixels` not listed in `kept` (ascending positions).
void ClearDropped(const std::vector<size_t>& pixels, const std::vector<uint32_t>& kept,
                  std::vector<uint8_t>* mask, std::vector<size_t>* kept_pixels) {
  std::vector<size_t> next;
  next.reserve(kept.size());
  size_t k = 0;
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (k < kept.size() && kept[k] == i) {
      next.push_back(pixels[i]);
      ++k;
    } else {
      (*mask)[pixels[i]] = 0;
    }
  }
  *kept_pixels = std::move(next);
}

}  // namespace

void PreprocessOptions::Check() const {
  CheckNested("segmentation", segmentation);
  CheckNested("outliers", outliers);
  CheckNested("small_clusters", small_clusters);
  CheckNested("normals", normals);
  CheckNested("mls", mls);
  CheckNested("voxel", voxel);
}

PointSet Preprocess(const Cloud& cloud, const std::vector<uint8_t>& mask,
                    const Intrinsics& intrinsics, const PreprocessOptions& options,
                    PreprocessReport* report, std::vector<uint8_t>* object_mask) {
  options.Check();
  EVALRUN_CHECK(mask.empty() || mask.size() == cloud.size(), "mask and cloud differ in size");
  PreprocessReport local;
  const Timer total;

  // 1. The object mask.
  std::vector<uint8_t> edited;  // a copy only once a step changes the mask
  const std::vector<uint8_t>* current = &mask;
  if (options.segmentation.enabled) {
    const Timer timer;
    SceneSegmentation segmentation = SegmentScene(cloud, options.segmentation);
    local.plane = segmentation.plane;
    local.segmented = segmentation.selected >= 0;
    edited = std::move(segmentation.mask);
    current = &edited;
    local.segmentation_ms = timer.ElapsedMs();
  }

  // 2-3. Filters on the object's points, written back into the mask.
  std::vector<size_t> pixels;
  const bool filtering = options.outliers.enabled || options.small_clusters.enabled;
  const bool gathered = filtering || object_mask != nullptr;
  if (gathered) {
    for (int y = cloud.y_begin; y < cloud.y_end; ++y) {
      for (int x = cloud.x_begin; x < cloud.x_end; ++x) {
        const size_t i = static_cast<size_t>(y) * cloud.width + x;
        if (cloud.IsValid(i) && (current->empty() || (*current)[i] != 0)) pixels.push_back(i);
      }
    }
  }
  local.object_pixels = pixels.size();
  if (filtering) {
    if (current != &edited) {
      if (current->empty()) {
        edited.assign(cloud.size(), 0);
        for (size_t i : pixels) edited[i] = 255;
      } else {
        edited = *current;
      }
      current = &edited;
    }
    const auto points_at = [&](const std::vector<size_t>& at) {
      std::vector<Eigen::Vector3f> xyz(at.size());
      for (size_t i = 0; i < at.size(); ++i) xyz[i] = cloud.xyz[at[i]];
      return xyz;
    };
    if (options.outliers.enabled) {
      const Timer timer;
      const size_t before = pixels.size();
      ClearDropped(pixels, StatisticalInliers(points_at(pixels), options.outliers), &edited,
                   &pixels);
      local.outliers_removed = before - pixels.size();
      local.outliers_ms = timer.ElapsedMs();
    }
    if (options.small_clusters.enabled) {
      const Timer timer;
      const size_t before = pixels.size();
      ClearDropped(pixels, ClusterFilterInliers(points_at(pixels), options.small_clusters), &edited,
                   &pixels);
      local.cluster_points_removed = before - pixels.size();
      local.small_clusters_ms = timer.ElapsedMs();
    }
  }
  if (object_mask != nullptr) {
    object_mask->assign(cloud.size(), 0);
    for (size_t i : pixels) (*object_mask)[i] = 255;
  }

  // 4. Normals.
  Timer timer;
  PointSet points =
      ExtractPointsWithNormals(cloud, *current, intrinsics, options.normals, &local.normals);
  local.normals_ms = timer.ElapsedMs();
  if (!gathered) local.object_pixels = local.normals.input_points;

  // 5-6. Up-sampling and down-sampling of the unorganized points.
  if (options.mls.enabled) {
    timer.Restart();
    points = UpsampleMls(points, options.mls, &local.mls);
    local.mls_ms = timer.ElapsedMs();
  }
  if (options.voxel.enabled) {
    timer.Restart();
    points = VoxelDownsample(points, options.voxel);
    local.voxel_ms = timer.ElapsedMs();
  }
  local.output_points = points.size();
  local.total_ms = total.ElapsedMs();
  if (report != nullptr) *report = local;
  return points;
}

}  // namespace evalrun
