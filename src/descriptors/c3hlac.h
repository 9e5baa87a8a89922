#pragma once

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// C3-HLAC (Kanezaki et al. 2011, Sec. III-A and III-C): colour auto-correlations of
// neighbouring voxels. The cloud is cut into `voxel_size` cells anchored at its centroid; each
// occupied voxel's mean colour v (8-bit scale) gives c = (r, r', g, g', b, b') with
// r = 255 sin(v_r pi / 510), r' = 255 cos(v_r pi / 510), and a binarised
// c_b = (r_b, 1 - r_b, g_b, 1 - g_b, b_b, 1 - b_b), r_b = [v_r > thresholds[0]], ... Sums
// over the voxels x and the 13 displacement vectors a_i (voxel_grid.h's order), free
// neighbours contributing 0:
//
// form 117, rotation invariant (VOSCH's):
//   [0, 6)     sum c(x) / 255
//   [6, 42)    sum_x sum_i c(x) c(x + a_i)^T / (65025 * 13), row-major 6 x 6
//   [42, 63)   upper triangle (row by row) of sum c(x) c(x)^T / 65025
//   [63, 69)   sum c_b(x)
//   [69, 105)  sum_x sum_i c_b(x) c_b(x + a_i)^T / 13
//   [105, 117) sum c_b(x) c_b(x)^T, cross-channel 2 x 2 blocks only (RG, RB, GB, each
//              row-major): the same-channel products repeat [63, 69) or are 0
// form 981 (ConVOSCH's): the 13 neighbour products kept apart, a_0 first:
//   [0, 6) / 255, [6, 474) 13 x 36 / 65025, [474, 495) 21 / 65025,
//   [495, 501), [501, 969) 13 x 36, [969, 981) 12, the binarised half unscaled.
// (The paper's 117-bin sentence swaps 21 and 12; its 981-bin sentence and the authors' code
// agree with this layout.) Raw sums: additive over parts of the voxel set.
//
// Rotation invariance of form 117 is exact for the first-order and self parts; the neighbour
// part sums c(x) c(x + a)^T over one of each pair {a, -a}, and a turn that maps some a_i to
// -a_j transposes that term, so it is exactly invariant where those products are symmetric
// (one colour per object, as in the paper's synthetic set), and its symmetric part always.
struct C3HlacOptions {
  double voxel_size = 0.01;
  Eigen::Vector3d thresholds = Eigen::Vector3d::Constant(127.5);
  // The paper's thresholds: Otsu's over the training voxels, learned by Fit before training.
  bool otsu = true;
  int form = 117;

  template <class V>
  void VisitFields(V& v) {
    v("voxel_size", voxel_size, "voxel edge, metres (the paper: 1 cm)");
    v("thresholds", thresholds,
      "[r, g, b] binarisation thresholds on the 8-bit scale (a channel is 1 above it); the "
      "paper uses Otsu's over the training voxels (OtsuThresholds)");
    v("otsu", otsu,
      "learn the thresholds from the training views by Otsu's method (the paper); false: use "
      "thresholds as given");
    v("form", form, "117 (rotation invariant, as in VOSCH) or 981 (as in ConVOSCH)");
  }
  void Check() const;
};

std::unique_ptr<Descriptor> CreateC3Hlac(const C3HlacOptions& options = {});

// Otsu's threshold (maximal between-class variance) per channel over the mean colours of the
// `voxel_size` voxels of all `training` clouds: the paper's binarisation thresholds. Returned
// on C3HlacOptions::thresholds' scale: a channel value v is 1 when v > threshold. Colours are
// histogrammed in 256 bins (rounded); where several splits tie (a gap between two modes) the
// middle one is taken. A channel whose voxels all fall in one bin (or no voxels) gets 127.5.
std::array<double, 3> OtsuThresholds(const std::vector<const PointSet*>& training,
                                     double voxel_size = 0.01);

// OtsuThresholds of the observations' points, as the options' [r, g, b] (Descriptor::Fit).
Eigen::Vector3d FittedThresholds(const std::vector<const Observation*>& training,
                                 double voxel_size);

}  // namespace evalrun
