#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "preprocess/backproject.h"
#include "preprocess/filters.h"
#include "preprocess/mls.h"
#include "preprocess/normals.h"
#include "preprocess/point_set.h"
#include "preprocess/segmentation.h"
#include "render/camera.h"

namespace evalrun {

// The preprocessing of one view, from its organized cloud to the object's points with normals
// that every descriptor consumes, in this order (each step can be switched off):
//   1. segmentation     plane removal + clustering picks the object (off: the given mask)
//   2. outliers         statistical outlier removal on the object's points
//   3. small clusters   drop specks, or keep only the largest cluster
//   4. normals          integral-image normals on the organized cloud (only the kept points)
//   5. mls              up-sampling of a sparse (far) cluster, with normals from the fit
//   6. voxel            voxel-grid down-sampling, colours and normals averaged
// Steps 2 and 3 run before the normals and act on the mask, so the normals are estimated
// without the outliers and still on the image grid.
struct PreprocessOptions {
  SegmentationOptions segmentation;
  OutlierOptions outliers;
  ClusterFilterOptions small_clusters;
  NormalOptions normals;
  MlsOptions mls;
  VoxelOptions voxel;

  template <class V>
  void VisitFields(V& v) {
    v("segmentation", segmentation, "find the object in a view with a planar background");
    v("outliers", outliers, "statistical outlier removal");
    v("small_clusters", small_clusters, "small-cluster rejection");
    v("normals", normals, "normal estimation");
    v("mls", mls, "moving-least-squares up-sampling of sparse clusters");
    v("voxel", voxel, "voxel-grid down-sampling");
  }
  void Check() const;
};

// What each step did and cost, for the trial's timing columns.
struct PreprocessReport {
  double segmentation_ms = 0, outliers_ms = 0, small_clusters_ms = 0, normals_ms = 0, mls_ms = 0,
         voxel_ms = 0, total_ms = 0;
  size_t object_pixels = 0;  // points in the object mask (after segmentation)
  size_t outliers_removed = 0;
  size_t cluster_points_removed = 0;
  NormalStats normals;
  MlsStats mls;
  size_t output_points = 0;
  bool segmented = false;  // segmentation ran and selected a cluster
  PlaneFit plane;          // when segmentation ran
};

// Runs the steps on `cloud`. `mask` (width * height, non-zero = object; empty = every point)
// is the object when segmentation is off and ignored when it is on. `object_mask`, when
// given, receives the final object mask (after steps 1-3). Throws OptionError for options
// that fail Check(). Deterministic and thread-safe.
PointSet Preprocess(const Cloud& cloud, const std::vector<uint8_t>& mask,
                    const Intrinsics& intrinsics, const PreprocessOptions& options,
                    PreprocessReport* report = nullptr,
                    std::vector<uint8_t>* object_mask = nullptr);

}  // namespace evalrun
