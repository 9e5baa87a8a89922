#include "geometry/point_index.h"

#include <algorithm>
#include <numeric>

#include "util/error.h"

namespace evalrun {
namespace {

// Points per leaf: scanning a few points beats testing more boxes (measured: 8 to 16 are
// within a few percent of each other in metrics_bench).
constexpr uint32_t kLeafSize = 12;

}  // namespace

PointIndex::PointIndex(const std::vector<Eigen::Vector3f>& points) {
  EVALRUN_CHECK(points.size() < std::numeric_limits<uint32_t>::max(),
                "too many points for a PointIndex");
  if (points.empty()) return;
  std::vector<uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  nodes_.reserve(4 * points.size() / kLeafSize + 2);  // leaves hold over kLeafSize / 2
  Build(0, static_cast<uint32_t>(points.size()), &order, points);
  points_.reserve(points.size());
  original_index_.reserve(points.size());
  for (uint32_t i : order) {
    points_.push_back(points[i].cast<double>());
    original_index_.push_back(i);
  }
}

uint32_t PointIndex::Build(uint32_t begin, uint32_t end, std::vector<uint32_t>* order,
                           const std::vector<Eigen::Vector3f>& input) {
  const uint32_t id = static_cast<uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3f lo = input[(*order)[begin]], hi = lo;
  for (uint32_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin(input[(*order)[i]]);
    hi = hi.cwiseMax(input[(*order)[i]]);
  }
  // The box in double holds the points exactly (float -> double is exact).
  nodes_[id].lo = lo.cast<double>();
  nodes_[id].hi = hi.cast<double>();
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;
  int dim = 0;
  (hi - lo).maxCoeff(&dim);
  const uint32_t mid = begin + (end - begin) / 2;
  // Ties broken by index, so which points share a node does not depend on the standard library.
  auto less = [&input, dim](uint32_t a, uint32_t b) {
    const float va = input[a][dim], vb = input[b][dim];
    return va < vb || (va == vb && a < b);
  };
  std::nth_element(order->begin() + begin, order->begin() + mid, order->begin() + end, less);
  const uint32_t left = Build(begin, mid, order, input);
  const uint32_t right = Build(mid, end, order, input);
  nodes_[id].left = left;  // not through a reference: Build may have grown nodes_
  nodes_[id].right = right;
  return id;
}

double PointIndex::BoxSquaredDistance(const Node& node, const Eigen::Vector3d& query) const {
  double sum = 0;
  for (int d = 0; d < 3; ++d) {
    // max() rather than branches: which side the query lies on is unpredictable.
    const double gap = std::max(0.0, std::max(node.lo[d] - query[d], query[d] - node.hi[d]));
    sum += gap * gap;
  }
  return sum;
}

double PointIndex::NearestSquaredDistance(const Eigen::Vector3d& query, double bound_sq,
                                          size_t* nearest) const {
  if (nodes_.empty()) return bound_sq;
  double best_sq = bound_sq;
  size_t best = nearest ? *nearest : 0;
  if (BoxSquaredDistance(nodes_[0], query) < best_sq) Search(0, query, &best_sq, &best);
  if (nearest) *nearest = best;
  return best_sq;
}

// Called only for nodes whose box is closer than the best distance so far; the nearer child
// first, so the farther one is more often pruned.
void PointIndex::Search(uint32_t id, const Eigen::Vector3d& query, double* best_sq,
                        size_t* best) const {
  const Node& node = nodes_[id];
  if (node.left == 0) {
    for (uint32_t i = node.begin; i < node.end; ++i) {
      const double d = SquaredDistance(points_[i], query);
      if (d < *best_sq) {
        *best_sq = d;
        *best = i;
      }
    }
    return;
  }
  const double left_sq = BoxSquaredDistance(nodes_[node.left], query);
  const double right_sq = BoxSquaredDistance(nodes_[node.right], query);
  const bool left_first = left_sq <= right_sq;
  const uint32_t first = left_first ? node.left : node.right;
  const uint32_t second = left_first ? node.right : node.left;
  if ((left_first ? left_sq : right_sq) < *best_sq) Search(first, query, best_sq, best);
  if ((left_first ? right_sq : left_sq) < *best_sq) Search(second, query, best_sq, best);
}

}  // namespace evalrun
