#pragma once

#include <memory>

#include "config/check.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// GRSD2 (Kanezaki et al. 2011, Sec. III-C), 20 bins: the additive GRSD of the VOSCH paper. The
// cloud is cut into `voxel_size` cells anchored at its centroid; each occupied voxel's surface
// is typed from PCL's RSD principal radii measured at the voxel's centroid against the whole
// cloud (search radius max(1 cm, voxel * sqrt(3) / 2), RSD's reference normal that of the
// point nearest the centroid, as with a sorted kd-tree; PCL's normal estimation and RSD
// formulas run over an exact grid search, voxel_grid.h): noise 0, plane 1, cylinder 2, sphere 3,
// edge 4; free cells are empty 5. T(i, j) counts every occupied voxel's 26 neighbours by
// (its class, the neighbour's class); the bins are T's upper triangle (i <= j) row by row,
// without symmetrising, (empty, empty) dropped. Raw counts: additive over parts of the voxel
// set. Shape only.
//
// Relation to PCL's GRSDEstimation ("grsd"), given the same voxels and classes: PCL's bin
// (i, j) is T(i, j) + T(j, i), i.e. twice ours between surface classes (T is symmetric there,
// so ours loses nothing) and equal to ours against empty; its 21st bin is always 0.
struct Grsd2Options {
  double voxel_size = 0.01;
  double normal_radius = 0.02;
  int subdivisions = 5;
  double plane_radius = 0.2;

  template <class V>
  void VisitFields(V& v) {
    v("voxel_size", voxel_size, "voxel edge, metres (the paper: 1 cm)");
    v("normal_radius", normal_radius,
      "normals are re-estimated over this radius, metres (the paper: 2 cm; RSD's class "
      "thresholds assume normals that smooth); 0 uses the observation's normals");
    v("subdivisions", subdivisions, "RSD distance bins (PCL's and the paper's 5)");
    v("plane_radius", plane_radius, "RSD radius cap, metres: larger radii are flat (0.2)");
  }
  void Check() const {
    CheckRange("voxel_size", voxel_size, 0.001, 1);
    if (normal_radius != 0) CheckRange("normal_radius", normal_radius, 0.001, 1);
    CheckRange("subdivisions", subdivisions, 1, 100);
    CheckRange("plane_radius", plane_radius, 0.12, 100);
  }
};

std::unique_ptr<Descriptor> CreateGrsd2(const Grsd2Options& options = {});

}  // namespace evalrun
