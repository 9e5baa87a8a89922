#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "descriptors/descriptor.h"

namespace evalrun {

// Ensemble of Shape Functions (Wohlkinger and Vincze, ROBIO 2011), 640 bins, as PCL's
// ESFEstimation computes it but with seeded sampling. The cloud is centred and scaled into a
// 64^3 voxel grid (occupied cells dilated by one); random point triples give three D2
// distances, the A3 angles and the D3 area; each line between two points is classified in,
// out or mixed by the occupied cells it crosses. Bins: A3 in/out/mixed, D3 in/out/mixed, D2
// in/out/mixed and the in-ratio of mixed lines, 64 each, summing to 1. Shape only (no normals,
// no colour).
struct EsfOptions {
  int samples = 20000;

  template <class V>
  void VisitFields(V& v) {
    v("samples", samples,
      "point triples drawn (PCL: 20000); fewer is faster and noisier, the histogram sums to 1 "
      "either way");
  }
  void Check() const { CheckRange("samples", samples, 100, 10000000); }
};

std::unique_ptr<Descriptor> CreateEsf(const EsfOptions& options = {});

// The ESF histogram of `xyz` in the given order, drawing triples from an RNG seeded with
// `seed`. Throws DescriptorError for fewer than 3 points, coincident points, or no triple that
// spans a triangle. The descriptor calls it with the points sorted and a seed from their count,
// which makes it independent of point order and position (see esf.cc).
std::vector<float> ComputeEsfHistogram(const std::vector<Eigen::Vector3f>& xyz, int samples,
                                       uint64_t seed);

}  // namespace evalrun
