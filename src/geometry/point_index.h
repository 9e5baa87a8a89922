#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace evalrun {

// Squared distance with a fixed order of operations. Eigen's squaredNorm() may associate the
// sum differently for different expressions (vectorised or not), and ADD-S <= ADD holds to the
// last bit only if every distance to the same point is computed the same way.
inline double SquaredDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double dx = a.x() - b.x(), dy = a.y() - b.y(), dz = a.z() - b.z();
  return dx * dx + dy * dy + dz * dz;
}

// Exact nearest-neighbour search over a fixed 3-D point set: a k-d tree split at the median of
// the widest dimension whose nodes keep the bounding box of their points. Model points lie on a
// surface, so a node's points fill only a thin part of its split cell; pruning by the points'
// own box instead of the cell is what keeps queries far from the model (a wrong pose) cheap.
// Written here because nanoflann is not available. Built once per object model; read-only
// afterwards, so any number of threads may query it.
class PointIndex {
 public:
  explicit PointIndex(const std::vector<Eigen::Vector3f>& points);

  size_t size() const { return points_.size(); }
  bool empty() const { return points_.empty(); }

  // The indexed points in tree order (spatially coherent: neighbours in this order are
  // neighbours in space), as doubles; `original_index(i)` is point i's index in the input.
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  size_t original_index(size_t i) const { return original_index_[i]; }

  // The squared distance from `query` to its nearest indexed point, and (when `nearest` is
  // given) that point's position in points(). `bound_sq` is an upper bound the caller already
  // knows, such as the squared distance to any indexed point: it prunes the search, and when no
  // point is strictly closer it is returned and `*nearest` is left unchanged, so the result is
  // exact whenever the bound is attained by some point. Empty index: returns bound_sq.
  double NearestSquaredDistance(const Eigen::Vector3d& query,
                                double bound_sq = std::numeric_limits<double>::infinity(),
                                size_t* nearest = nullptr) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;  // bounding box of the node's points
    uint32_t begin = 0;      // the node's points are points_[begin, end)
    uint32_t end = 0;
    uint32_t left = 0;  // children's indices in nodes_; 0 for a leaf (the root is nobody's child)
    uint32_t right = 0;
  };

  uint32_t Build(uint32_t begin, uint32_t end, std::vector<uint32_t>* order,
                 const std::vector<Eigen::Vector3f>& input);
  double BoxSquaredDistance(const Node& node, const Eigen::Vector3d& query) const;
  void Search(uint32_t node, const Eigen::Vector3d& query, double* best_sq, size_t* best) const;

  std::vector<Eigen::Vector3d> points_;
  std::vector<size_t> original_index_;
  std::vector<Node> nodes_;
};

}  // namespace evalrun
