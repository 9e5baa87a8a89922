#pragma once

// Geometric checks shared by the primitive and loader tests.

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"

namespace evalrun::testing {

// A vertex set with tolerant membership queries (hash grid of `tolerance`-sized cells).
class PointSet {
 public:
  PointSet(const std::vector<Eigen::Vector3f>& points, double tolerance)
      : points_(points), tolerance_(tolerance) {
    for (size_t i = 0; i < points.size(); ++i) cells_[Key(Cell(points[i]))].push_back(i);
  }
  bool Contains(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (size_t i : it->second)
            if ((points_[i] - p).norm() <= tolerance_) return true;
        }
    return false;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    return (p.cast<double>() / tolerance_).array().floor().cast<int>();
  }
  static uint64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<uint64_t>(c.x() & 0x1FFFFF) << 42) |
           (static_cast<uint64_t>(c.y() & 0x1FFFFF) << 21) |
           static_cast<uint64_t>(c.z() & 0x1FFFFF);
  }
  const std::vector<Eigen::Vector3f>& points_;
  double tolerance_;
  std::unordered_map<uint64_t, std::vector<size_t>> cells_;
};

// Directed edges (between welded positions) that have no opposite twin: zero for a closed,
// consistently wound mesh.
inline size_t UnpairedEdges(const Mesh& mesh, double weld = 1e-6) {
  using Key = std::tuple<long, long, long>;
  const auto key = [&](int v) {
    const Eigen::Vector3f& p = mesh.positions[v];
    return Key(std::lround(p.x() / weld), std::lround(p.y() / weld), std::lround(p.z() / weld));
  };
  std::map<std::pair<Key, Key>, int> balance;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const Key a = key(t[k]), b = key(t[(k + 1) % 3]);
      if (a < b) {
        ++balance[{a, b}];
      } else {
        --balance[{b, a}];
      }
    }
  }
  size_t unpaired = 0;
  for (const auto& [edge, count] : balance) unpaired += static_cast<size_t>(std::abs(count));
  return unpaired;
}

inline Eigen::Vector3d GeometricNormal(const Mesh& mesh, const Eigen::Vector3i& t) {
  const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>();
  const Eigen::Vector3d b = mesh.positions[t[1]].cast<double>();
  const Eigen::Vector3d c = mesh.positions[t[2]].cast<double>();
  return (b - a).cross(c - a);
}

inline Eigen::Vector3d TriangleCentroid(const Mesh& mesh, const Eigen::Vector3i& t) {
  return (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]).cast<double>() / 3;
}

}  // namespace evalrun::testing
