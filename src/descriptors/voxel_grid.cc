#include "descriptors/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "descriptors/descriptor_common.h"

namespace evalrun::vosch_internal {

const std::array<Cell, 13> kDisplacements = {{
    {-1, -1, -1},
    {-1, 0, -1},
    {-1, 1, -1},
    {0, -1, -1},
    {0, 0, -1},
    {0, 1, -1},
    {1, -1, -1},
    {1, 0, -1},
    {1, 1, -1},
    {-1, -1, 0},
    {0, -1, 0},
    {1, -1, 0},
    {-1, 0, 0},
}};

SurfaceClass ClassifyRadii(float r_min, float r_max) {
  if (r_min > 0.100) return kPlane;
  if (r_max > 0.175) return kCylinder;
  if (r_min < 0.015) return kNoise;
  if (r_max - r_min < 0.050) return kSphere;
  return kEdge;
}

namespace {

void LinkNeighbours(VoxelGrid* grid) {
  const std::vector<Cell>& cells = grid->cells;
  grid->neighbours.assign(cells.size(), {});
  for (size_t v = 0; v < cells.size(); ++v) {
    for (int k = 0; k < 26; ++k) {
      const Cell& d = kDisplacements[k % 13];
      const int32_t sign = k < 13 ? 1 : -1;
      const Cell target = {cells[v][0] + sign * d[0], cells[v][1] + sign * d[1],
                           cells[v][2] + sign * d[2]};
      // Binary search: a few hundred voxels per object, and no bounding-box-sized array.
      const auto it = std::lower_bound(cells.begin(), cells.end(), target);
      grid->neighbours[v][k] =
          it != cells.end() && *it == target ? static_cast<int32_t>(it - cells.begin()) : -1;
    }
  }
}

}  // namespace

VoxelGrid BuildVoxelGrid(const PointSet& points, double leaf) {
  VoxelGrid grid;
  grid.leaf = leaf;
  grid.origin = descriptors_internal::Centroid(points) - Eigen::Vector3d::Constant(leaf / 2);
  const size_t n = points.size();
  // Cells as PCL's VoxelGrid computes them (float coordinates times the float inverse leaf), so
  // GRSD2's voxels are PCL GRSD's at the same leaf and anchor.
  const float inverse_leaf = 1.0f / static_cast<float>(leaf);
  std::vector<Eigen::Vector3f> shifted(n);
  std::vector<Cell> point_cells(n);
  for (size_t i = 0; i < n; ++i) {
    shifted[i] = (points.xyz[i].cast<double>() - grid.origin).cast<float>();
    for (int a = 0; a < 3; ++a) {
      const float c = std::floor(shifted[i][a] * inverse_leaf);
      if (!(std::abs(c) < static_cast<float>(1 << 30)))
        throw std::invalid_argument("a point lies too far from the centroid for the voxel size");
      point_cells[i][a] = static_cast<int32_t>(c);
    }
  }
  const bool with_normals = points.has_normals();
  grid.order.resize(n);
  std::iota(grid.order.begin(), grid.order.end(), 0u);
  std::sort(grid.order.begin(), grid.order.end(), [&](uint32_t a, uint32_t b) {
    if (point_cells[a] != point_cells[b]) return point_cells[a] < point_cells[b];
    for (int i = 0; i < 3; ++i) {
      if (points.xyz[a][i] != points.xyz[b][i]) return points.xyz[a][i] < points.xyz[b][i];
    }
    if (!with_normals) return false;
    for (int i = 0; i < 3; ++i) {
      if (points.normals[a][i] != points.normals[b][i])
        return points.normals[a][i] < points.normals[b][i];
    }
    return false;
  });

  const bool with_colours = points.rgb.size() == n;
  grid.xyz.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = grid.order[k];
    grid.xyz[k] = shifted[i];
    if (k == 0 || point_cells[i] != grid.cells.back()) {
      grid.begin.push_back(static_cast<uint32_t>(k));
      grid.cells.push_back(point_cells[i]);
    }
  }
  grid.begin.push_back(static_cast<uint32_t>(n));
  const size_t voxels = grid.cells.size();
  grid.centroids.resize(voxels);
  grid.colours.assign(voxels, Eigen::Vector3d::Zero());
  for (size_t v = 0; v < voxels; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), colour = Eigen::Vector3d::Zero();
    for (uint32_t k = grid.begin[v]; k < grid.begin[v + 1]; ++k) {
      sum += grid.xyz[k].cast<double>();
      if (with_colours) {
        const Rgb8& c = points.rgb[grid.order[k]];
        colour += Eigen::Vector3d(c[0], c[1], c[2]);
      }
    }
    const double count = grid.begin[v + 1] - grid.begin[v];
    grid.centroids[v] = (sum / count).cast<float>();
    grid.colours[v] = colour / count;
  }
  LinkNeighbours(&grid);
  return grid;
}

VoxelGrid FromCells(std::vector<Cell> cells, std::vector<Eigen::Vector3d> colours, double leaf) {
  if (colours.size() != cells.size())
    throw std::invalid_argument("FromCells: one colour per cell expected");
  std::vector<size_t> order(cells.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cells[a] < cells[b]; });
  VoxelGrid grid;
  grid.leaf = leaf;
  for (size_t i : order) {
    if (!grid.cells.empty() && grid.cells.back() == cells[i])
      throw std::invalid_argument("FromCells: duplicate cell");
    grid.cells.push_back(cells[i]);
    grid.colours.push_back(colours[i]);
    grid.centroids.push_back((Eigen::Vector3d(cells[i][0], cells[i][1], cells[i][2]).array() + 0.5)
                                 .matrix()
                                 .cast<float>() *
                             static_cast<float>(leaf));
  }
  LinkNeighbours(&grid);
  return grid;
}

VoxelGrid ObservationGrid(std::string_view descriptor, const Observation& observation,
                          double leaf) {
  try {
    return BuildVoxelGrid(observation.points, leaf);
  } catch (const std::invalid_argument& e) {
    descriptors_internal::Fail(descriptor, observation, e.what());
  }
}

}  // namespace evalrun::vosch_internal
