#include "preprocess/neighbour_grid.h"

#include <numeric>

#include "util/error.h"

namespace evalrun::preprocess_internal {
namespace {

uint64_t Mix(uint64_t x) {  // SplitMix64 finaliser: spreads packed cell keys over the table
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

constexpr int kMaxDim = (1 << 20);  // cells per axis; keys hold 21 bits each

}  // namespace

float NeighbourGrid::CellSizeForKnn(const std::vector<Eigen::Vector3f>& points, int k) {
  if (points.size() < 2) return 1.0f;
  // The point spacing from cell occupancy: halve the cell until a subsample of the points has
  // fewer than 4 per occupied cell; on a surface the occupied cells then cover about its
  // area, so spacing ~ cell * sqrt(occupied / n). (The bounding box alone overestimates the
  // area of a curved or hollow object several times.)
  const size_t stride = std::max<size_t>(1, points.size() / 2048);
  std::vector<Eigen::Vector3f> sample;
  for (size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);
  Eigen::Vector3f lo = sample[0], hi = sample[0];
  for (const Eigen::Vector3f& p : sample) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  float cell = std::max((hi - lo).maxCoeff(), 1e-6f);
  size_t occupied = 1;
  std::vector<uint64_t> keys(sample.size());
  for (int round = 0; round < 24; ++round) {
    const float inv = 1.0f / cell;
    for (size_t i = 0; i < sample.size(); ++i) {
      const Eigen::Vector3f c = ((sample[i] - lo) * inv).array().floor();
      keys[i] = Key(static_cast<int>(c.x()) & 0x1fffff, static_cast<int>(c.y()) & 0x1fffff,
                    static_cast<int>(c.z()) & 0x1fffff);
    }
    std::sort(keys.begin(), keys.end());
    occupied = static_cast<size_t>(std::unique(keys.begin(), keys.end()) - keys.begin());
    if (sample.size() < 4 * occupied) break;
    cell *= 0.5f;
  }
  const float spacing =
      cell * std::sqrt(static_cast<float>(occupied) * stride / static_cast<float>(points.size()));
  // Nearest() stops after the ring whose distance bound passes the k-th neighbour: cells of
  // ~0.4 sqrt(k) spacings hold the k nearest within two rings.
  return std::max(spacing * std::max(1.0f, 0.4f * std::sqrt(static_cast<float>(k))), 1e-6f);
}

NeighbourGrid::NeighbourGrid(const std::vector<Eigen::Vector3f>& points, float cell_size)
    : points_(&points) {
  if (points.empty()) return;
  Eigen::Vector3f lo = points[0], hi = points[0];
  for (const Eigen::Vector3f& p : points) {
    EVALRUN_CHECK(p.allFinite(), "neighbour search needs finite points");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const float longest = (hi - lo).maxCoeff();
  cell_ = std::max({cell_size, longest / (kMaxDim - 1), 1e-9f});
  inv_cell_ = 1.0f / cell_;
  origin_ = lo;
  for (int a = 0; a < 3; ++a) {
    dims_[a] = std::min(kMaxDim, static_cast<int>(std::floor((hi[a] - lo[a]) * inv_cell_)) + 1);
  }
  std::vector<uint64_t> keys(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    int c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::min(dims_[a] - 1, std::max(0, CellCoord(points[i][a], a)));
    keys[i] = Key(c[0], c[1], c[2]);
  }
  order_.resize(points.size());
  std::iota(order_.begin(), order_.end(), 0u);
  std::sort(order_.begin(), order_.end(),
            [&](uint32_t a, uint32_t b) { return keys[a] != keys[b] ? keys[a] < keys[b] : a < b; });
  for (uint32_t k = 0; k < order_.size(); ++k) {
    const uint64_t key = keys[order_[k]];
    if (cells_.empty() || cells_.back().key != key) cells_.push_back({key, k, k});
    cells_.back().end = k + 1;
  }
  // A dense table when it is not much larger than the points: one lookup per row of cells.
  const size_t total = static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2];
  if (total <= 8 * points.size() + 65536) {
    start_.assign(total + 1, 0);
    const auto id = [&](uint64_t key) {
      const size_t x = key & 0x1fffff, y = (key >> 21) & 0x1fffff, z = key >> 42;
      return (z * dims_[1] + y) * dims_[0] + x;
    };
    // Counts per cell, then an exclusive prefix sum.
    for (const Cell& c : cells_) start_[id(c.key)] = c.end - c.begin;
    uint32_t running = 0;
    for (size_t c = 0; c <= total; ++c) {
      const uint32_t count = start_[c];
      start_[c] = running;
      running += count;
    }
    cells_.clear();
    return;
  }
  size_t slots = 16;
  while (slots < 2 * cells_.size()) slots *= 2;
  slots_.assign(slots, -1);
  slot_mask_ = slots - 1;
  for (size_t c = 0; c < cells_.size(); ++c) {
    uint64_t s = Mix(cells_[c].key) & slot_mask_;
    while (slots_[s] >= 0) s = (s + 1) & slot_mask_;
    slots_[s] = static_cast<int32_t>(c);
  }
}

const NeighbourGrid::Cell* NeighbourGrid::Find(int x, int y, int z) const {
  const uint64_t key = Key(x, y, z);
  for (uint64_t s = Mix(key) & slot_mask_;; s = (s + 1) & slot_mask_) {
    const int32_t c = slots_[s];
    if (c < 0) return nullptr;
    if (cells_[c].key == key) return &cells_[c];
  }
}

void NeighbourGrid::Nearest(const Eigen::Vector3f& q, size_t k, std::vector<Neighbour>* out) const {
  out->clear();
  if (k == 0 || points_->empty()) return;
  // The centre cell, unclamped (q may lie outside the grid).
  int centre[3], reach = 0;
  for (int a = 0; a < 3; ++a) {
    const float c = std::floor((q[a] - origin_[a]) * inv_cell_);
    centre[a] = static_cast<int>(std::clamp(c, -2.0f * kMaxDim, 2.0f * kMaxDim));
    reach = std::max({reach, std::abs(centre[a]), std::abs(dims_[a] - 1 - centre[a])});
  }
  // Candidates ring by ring; once k of them lie within the distance bound of the rings
  // visited so far, no farther cell can hold a nearer point.
  const auto visit = [&](int x0, int x1, int y, int z) {
    const auto [begin, end] = Run(x0, x1, y, z);
    for (uint32_t j = begin; j < end; ++j) {
      const uint32_t i = order_[j];
      out->push_back({((*points_)[i] - q).squaredNorm(), i});
    }
  };
  for (int s = 0; s <= reach; ++s) {
    // The cells at Chebyshev distance s from the centre cell, inside the grid.
    const int z0 = std::max(0, centre[2] - s), z1 = std::min(dims_[2] - 1, centre[2] + s);
    const int y0 = std::max(0, centre[1] - s), y1 = std::min(dims_[1] - 1, centre[1] + s);
    const int x0 = std::max(0, centre[0] - s), x1 = std::min(dims_[0] - 1, centre[0] + s);
    if (x0 > x1) continue;
    for (int z = z0; z <= z1; ++z) {
      for (int y = y0; y <= y1; ++y) {
        if (std::abs(z - centre[2]) == s || std::abs(y - centre[1]) == s) {
          visit(x0, x1, y, z);
        } else {
          if (centre[0] - s >= 0) visit(centre[0] - s, centre[0] - s, y, z);
          if (s > 0 && centre[0] + s < dims_[0]) visit(centre[0] + s, centre[0] + s, y, z);
        }
      }
    }
    if (out->size() < k) continue;
    // Every cell farther out is at least s cells away from q's cell.
    const float bound = static_cast<float>(s) * cell_;
    const float bound2 = bound * bound;
    size_t inside = 0;
    for (const Neighbour& n : *out) inside += n.squared_distance <= bound2;
    if (inside >= k || s == reach) break;
  }
  const size_t n = std::min(k, out->size());
  std::partial_sort(out->begin(), out->begin() + n, out->end());
  out->resize(n);
}

}  // namespace evalrun::preprocess_internal
