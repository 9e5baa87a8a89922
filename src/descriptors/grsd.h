#pragma once

#include <memory>

#include "config/check.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// Global Radius-based Surface Descriptor (Marton et al., IJRR 2011; the additive GRSD2 of
// Kanezaki et al., 2011) as PCL's GRSDEstimation computes it, 21 bins. The cloud is voxelised; each
// voxel's surface is typed from its RSD principal radii (noise/corner, plane, cylinder, sphere,
// edge) and every occupied voxel counts its 26 neighbours' types (empty is a sixth type) into a
// 6 x 6 transition matrix T. The histogram is the upper triangle of T + T^T, row by row (bin
// (i, j), i <= j; the diagonal counts each pair twice; bin 20, empty-empty, is always 0). Raw
// counts, not normalised: they grow with the visible surface (the additive property). Shape
// only; needs normals.
//
// PCL's GRSDEstimation steps (pcl::VoxelGrid, pcl::RSDEstimation, its surface types), with two
// changes that make the histogram a function of the shape rather than of where it stands: the
// voxel grid is anchored at the cloud's centroid (centroid at a cell centre), not at the camera
// origin; and RSD's reference normal is that of the point nearest the voxel centroid, where
// PCL's unsorted search takes an arbitrary neighbour (so float rounding after a translation
// re-typed a quarter of a sphere's voxels).
struct GrsdOptions {
  double radius = 0.025;
  int subdivisions = 5;
  double plane_radius = 0.2;

  template <class V>
  void VisitFields(V& v) {
    v("radius", radius,
      "voxel size and RSD neighbourhood radius, metres: PCL's setRadiusSearch sets both "
      "(2.5 cm as in Marton et al. and the OUR-CVFH/ESF/GRSD comparison; PCL's test uses 3 cm)");
    v("subdivisions", subdivisions,
      "RSD distance bins (PCL's 5, for which its radius bias correction was tuned)");
    v("plane_radius", plane_radius,
      "RSD radius cap, metres: larger radii count as flat (PCL's 0.2; at least 0.12 so flat "
      "voxels still type as planes against GRSD's fixed 0.1 m threshold)");
  }
  void Check() const {
    CheckRange("radius", radius, 0.001, 10);
    CheckRange("subdivisions", subdivisions, 1, 100);
    CheckRange("plane_radius", plane_radius, 0.12, 100);
  }
};

std::unique_ptr<Descriptor> CreateGrsd(const GrsdOptions& options = {});

}  // namespace evalrun
