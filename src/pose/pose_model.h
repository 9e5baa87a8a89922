#pragma once

// What pose estimation needs of one object model, built once per object and shared read-only
// by every trial thread.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"
#include "geometry/point_index.h"

namespace evalrun {

// Points on an object's surface in its model frame (metres), their unit outward normals, and an
// exact nearest-neighbour index over them. Triangle meshes are sampled uniformly by area
// (seeded): ICP and verification measure distances to the surface, and a mesh's vertices are
// far from uniform (a box has 8 corners and nothing on its faces). Point clouds
// (mesh.is_point_cloud, or no triangles) keep their vertices, evenly subsampled to max_points;
// their normals are the mesh's when it has them, else PCA normals turned away from the centroid.
// Immutable after construction, so concurrent reads need no locking.
class PoseModel {
 public:
  // `seed` is mixed with object.id, so one experiment seed gives every object its own sample.
  // The same (object, max_points, seed) always gives the same points. max_points >= 1.
  PoseModel(const ObjectModel& object, size_t max_points, uint64_t seed);

  const std::string& id() const { return id_; }
  // Parallel arrays; empty only for an empty mesh.
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }
  // Over points(); its results are positions in index().points(), whose normal is
  // tree_normal(position) (the same normal as normals()[index().original_index(position)]).
  const PointIndex& index() const { return index_; }
  const Eigen::Vector3d& tree_normal(size_t position) const { return tree_normals_[position]; }
  size_t size() const { return points_.size(); }
  bool empty() const { return points_.empty(); }

  static constexpr size_t kNoPoint = std::numeric_limits<size_t>::max();

  // The nearest model point to `query` among those with squared distance < bound_sq: its
  // position in index().points() in *nearest and its squared distance, or kNoPoint and
  // +infinity when there is none. Exact, like index(), but `hint` (a position in
  // index().points(), or kNoPoint), when near the answer, makes it several times cheaper: ICP
  // passes each point's previous match. It looks among the hint's neighbours within
  // neighbour_radius() (and theirs, a few hops): once the best found is closer than its
  // distance to the search centre allows anything outside that neighbourhood to be, it is the
  // nearest; otherwise the k-d tree finishes the search under the bound found so far.
  double Nearest(const Eigen::Vector3d& query, size_t hint, double bound_sq, size_t* nearest) const;
  double neighbour_radius() const { return neighbour_radius_; }

 private:
  struct Sample {
    std::vector<Eigen::Vector3f> points, normals;
    double area = 0;  // surface area sampled, m^2 (0: unknown)
  };
  void BuildNeighbours(double area);
  PoseModel(std::string id, Sample sample);

  std::string id_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<Eigen::Vector3f> normals_;
  PointIndex index_;
  std::vector<Eigen::Vector3d> tree_normals_;  // normals in index order, for the ICP inner loop
  // Per index position, every other position within neighbour_radius_ (inclusive), nearest
  // first, CSR: neighbours_[neighbour_begin_[i] .. neighbour_begin_[i + 1]). Radius 0: none.
  struct Neighbour {
    float distance;  // to the row's point
    uint32_t index;  // position in index().points()
  };
  double neighbour_radius_ = 0;
  std::vector<uint32_t> neighbour_begin_;
  std::vector<Neighbour> neighbours_;
};

}  // namespace evalrun
