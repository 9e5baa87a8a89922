#pragma once

// The voxel grid shared by the VOSCH family (GRSD2, C3-HLAC, VOSCH, ConVOSCH; Kanezaki et al.,
// "Voxelized Shape and Color Histograms for RGB-D", IROS 2011 workshop): occupied cells with
// their centroid and mean colour, the 26-neighbour links, and the histogram kernels. Private to
// src/descriptors (and their tests); no PCL here.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "descriptors/descriptor.h"
#include "preprocess/point_set.h"

namespace evalrun::vosch_internal {

using Cell = std::array<int32_t, 3>;

// The 13 displacement vectors a_0 .. a_12 (half of the 26 neighbours; the other half are their
// negations): (i, j, -1) for i, j in {-1, 0, 1} (i outer), then (i, -1, 0) for i in {-1, 0, 1},
// then (-1, 0, 0). The 981-bin C3-HLAC keeps one 36-bin block per vector, in this order.
extern const std::array<Cell, 13> kDisplacements;

// Surface classes of GRSD2 voxels; kEmpty marks free neighbours.
enum SurfaceClass : int8_t {
  kNoise = 0,
  kPlane = 1,
  kCylinder = 2,
  kSphere = 3,
  kEdge = 4,
  kEmpty = 5
};

// The GRSD class of a voxel from its RSD principal radii (metres): plane if r_min > 0.100,
// else cylinder if r_max > 0.175, else noise if r_min < 0.015, else sphere if
// r_max - r_min < 0.050, else edge. Float, as RSD gives them and PCL's GRSD compares them
// (the difference rounded in float).
SurfaceClass ClassifyRadii(float r_min, float r_max);

struct VoxelGrid {
  double leaf = 0.01;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // corner of cell (0, 0, 0), input frame

  // Points (minus origin, rounded once to float), grouped by voxel: voxel v holds
  // xyz[begin[v] .. begin[v + 1]). order[k] is xyz[k]'s index in the input. Empty for grids
  // made from cells (FromCells).
  std::vector<Eigen::Vector3f> xyz;
  std::vector<uint32_t> order;
  std::vector<uint32_t> begin;

  // Per occupied voxel, sorted by cell (x, then y, then z).
  std::vector<Cell> cells;
  std::vector<Eigen::Vector3f> centroids;  // origin-relative, float as PCL's VoxelGrid
  std::vector<Eigen::Vector3d> colours;    // mean RGB in [0, 255]; 0 without colours
  // neighbours[v][k]: the voxel at cells[v] + d_k, or -1 when free, where d_k is
  // kDisplacements[k] for k < 13 and -kDisplacements[k - 13] after.
  std::vector<std::array<int32_t, 26>> neighbours;

  size_t size() const { return cells.size(); }
};

// Voxelises `points` into `leaf`-sized cells anchored so that the points' centroid is a cell
// centre (the histograms then follow the shape, not where it stands, and a 90-degree turn about
// a grid axis maps cells onto cells). Points are grouped in a canonical order (by cell, then
// coordinates, then normal), so the result does not depend on the input order. Throws
// std::invalid_argument when a coordinate is more than 2^30 leaves from the centroid.
VoxelGrid BuildVoxelGrid(const PointSet& points, double leaf);

// A grid of hand-made cells (tests): any order, no duplicates; colours per cell.
VoxelGrid FromCells(std::vector<Cell> cells, std::vector<Eigen::Vector3d> colours,
                    double leaf = 0.01);

// Which voxels act as references (sources): null for all, else one flag per voxel. Neighbours
// are always looked up in the whole grid, which is what makes the histograms additive: the
// histogram over a set of reference voxels is the sum of those over any partition of it.
using ReferenceMask = std::vector<uint8_t>;

// GRSD2, 20 bins: T(i, j) counts (reference voxel of class i, neighbour of class j, kEmpty for
// free) over all 26 neighbours; bins are T's upper triangle (i <= j) row by row, without
// symmetrising and without (empty, empty) (an empty voxel is never a reference). Raw counts.
std::vector<float> Grsd2Histogram(const VoxelGrid& grid, const std::vector<int8_t>& classes,
                                  const ReferenceMask* reference = nullptr);

// C3-HLAC (see c3hlac.h for the layouts): form 117 (rotation invariant) or 981.
std::vector<float> C3HlacHistogram(const VoxelGrid& grid, const Eigen::Vector3d& thresholds,
                                   int form, const ReferenceMask* reference = nullptr);

// Per-voxel GRSD classes from RSD at the voxel centroids against the grid's points
// (grsd2.cc): what PCL's NormalEstimation and RSDEstimation with a sorted kd-tree give, up to
// float rounding of the covariances, computed over an exact grid search (several times
// faster). `normals` are the grid's points' normals, in grid order (xyz[k] has normals[k]);
// when `normal_radius` > 0 they are re-estimated over that radius instead, at the points RSD
// reads (and `normals` only fills in where a point has fewer than 3 neighbours; may be empty).
std::vector<int8_t> ClassifySurfaces(const VoxelGrid& grid,
                                     const std::vector<Eigen::Vector3f>& normals,
                                     const Eigen::Vector3f& viewpoint, double normal_radius,
                                     int subdivisions, double plane_radius);

// For the descriptors: BuildVoxelGrid of the observation's points, and the GRSD2 classes of its
// voxels (the observation's normals, or re-estimated over `normal_radius` when > 0), failing
// with a DescriptorError naming `descriptor` and the observation.
VoxelGrid ObservationGrid(std::string_view descriptor, const Observation& observation, double leaf);
std::vector<int8_t> ObservationClasses(std::string_view descriptor, const Observation& observation,
                                       const VoxelGrid& grid, double normal_radius,
                                       int subdivisions, double plane_radius);

}  // namespace evalrun::vosch_internal
