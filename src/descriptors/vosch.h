#pragma once

#include <memory>

#include <Eigen/Core>

#include "config/check.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// VOSCH and ConVOSCH (Kanezaki et al. 2011, Sec. III-C/D): shape and colour of one voxel grid.
//   "vosch":    GRSD2 (20) then C3-HLAC form 117 = 137 bins, raw sums (additive, rotation
//               invariant as C3-HLAC-117 is, see c3hlac.h).
//   "convosch": GRSD2 (20) then C3-HLAC form 981 = 1,001 bins, divided by the largest bin
//               (the paper's "normalized into [0, 1]"): scale-free, not additive, and not
//               rotation invariant (the 13 neighbour blocks follow the grid axes).
// Both halves see the same voxels (grsd2.h, c3hlac.h for the parts).
struct VoschOptions {
  double voxel_size = 0.01;
  double normal_radius = 0.02;
  int subdivisions = 5;
  double plane_radius = 0.2;
  Eigen::Vector3d thresholds = Eigen::Vector3d::Constant(127.5);
  // The paper's thresholds: Otsu's over the training voxels, learned by Fit before training.
  bool otsu = true;

  template <class V>
  void VisitFields(V& v) {
    v("voxel_size", voxel_size, "voxel edge, metres (the paper: 1 cm)");
    v("normal_radius", normal_radius,
      "GRSD2's normals are re-estimated over this radius, metres (the paper: 2 cm); 0 uses "
      "the observation's normals");
    v("subdivisions", subdivisions, "RSD distance bins (PCL's and the paper's 5)");
    v("plane_radius", plane_radius, "RSD radius cap, metres: larger radii are flat (0.2)");
    v("thresholds", thresholds,
      "[r, g, b] C3-HLAC binarisation thresholds on the 8-bit scale; the paper uses Otsu's "
      "over the training voxels (OtsuThresholds in c3hlac.h)");
    v("otsu", otsu,
      "learn the thresholds from the training views by Otsu's method (the paper); false: use "
      "thresholds as given");
  }
  void Check() const;
};

using ConvoschOptions = VoschOptions;

std::unique_ptr<Descriptor> CreateVosch(const VoschOptions& options = {});
std::unique_ptr<Descriptor> CreateConvosch(const ConvoschOptions& options = {});

}  // namespace evalrun
