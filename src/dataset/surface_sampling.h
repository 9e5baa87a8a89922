#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"
#include "util/random.h"

namespace evalrun {

// One point drawn uniformly by area on a triangle mesh (model frame), with where it lies: its
// triangle and barycentric weights, so a caller can interpolate anything per vertex (colours,
// texture coordinates) at it.
struct SurfaceSample {
  Eigen::Vector3f point;
  Eigen::Vector3f normal;  // interpolated vertex normals where the mesh has them, else the face's
  uint32_t triangle = 0;
  double wa = 0, wb = 0, wc = 0;  // weights of the triangle's vertices 0, 1, 2
};

// `count` samples by area, each from three draws of `rng` (triangle, then two for the position:
// the square root of the first, Osada et al. 2002), so the same rng state gives the same
// samples. Returns the total area (square metres; 0 and no samples for a mesh without area).
double SampleSurface(const Mesh& mesh, size_t count, Rng* rng, std::vector<SurfaceSample>* out);

// A uniform double in [0, 1) from the top 53 bits of one draw (the same on every platform,
// unlike std::uniform_real_distribution).
inline double Uniform01(Rng* rng) { return static_cast<double>((*rng)() >> 11) * 0x1.0p-53; }

}  // namespace evalrun
