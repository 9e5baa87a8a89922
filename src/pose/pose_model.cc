#include "pose/pose_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "dataset/point_normals.h"
#include "dataset/surface_sampling.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

// Area-uniform points and normals (dataset/surface_sampling.h); returns the total area.
double SampleTriangles(const Mesh& mesh, size_t count, Rng* rng,
                       std::vector<Eigen::Vector3f>* points,
                       std::vector<Eigen::Vector3f>* normals) {
  std::vector<SurfaceSample> samples;
  const double area = SampleSurface(mesh, count, rng, &samples);
  points->reserve(samples.size());
  normals->reserve(samples.size());
  for (const SurfaceSample& sample : samples) {
    points->push_back(sample.point);
    normals->push_back(sample.normal);
  }
  return area;
}

void SubsamplePointCloud(const Mesh& mesh, size_t count, std::vector<Eigen::Vector3f>* points,
                         std::vector<Eigen::Vector3f>* normals) {
  const size_t n = mesh.positions.size();
  const size_t keep = std::min(n, count);
  std::vector<size_t> chosen(keep);
  for (size_t i = 0; i < keep; ++i) chosen[i] = i * n / keep;  // evenly spread over the input
  for (size_t i : chosen) points->push_back(mesh.positions[i]);
  if (mesh.normals.size() == n) {
    for (size_t i : chosen) normals->push_back(mesh.normals[i]);
    return;
  }
  if (points->size() < 3) {
    normals->assign(points->size(), Eigen::Vector3f::UnitZ());
    return;
  }
  *normals = AnalysePointNeighbourhoods(*points, 10).normals;
  // Outward for a roughly convex object; only point-to-plane ICP uses the normals, and there
  // the sign cancels.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& q : *points) centroid += q.cast<double>();
  centroid /= static_cast<double>(points->size());
  for (size_t i = 0; i < points->size(); ++i)
    if (((*points)[i].cast<double>() - centroid).dot((*normals)[i].cast<double>()) < 0)
      (*normals)[i] = -(*normals)[i];
}

}  // namespace

PoseModel::PoseModel(const ObjectModel& object, size_t max_points, uint64_t seed)
    : PoseModel(object.id, [&] {
        EVALRUN_CHECK(max_points >= 1, "PoseModel needs max_points >= 1");
        Sample sample;
        const Mesh& mesh = object.mesh;
        if (mesh.is_point_cloud || mesh.triangles.empty()) {
          SubsamplePointCloud(mesh, max_points, &sample.points, &sample.normals);
        } else {
          Rng rng = MakeRng(seed, {"pose_model", object.id});
          sample.area = SampleTriangles(mesh, max_points, &rng, &sample.points, &sample.normals);
        }
        return sample;
      }()) {}

PoseModel::PoseModel(std::string id, Sample sample)
    : id_(std::move(id)),
      points_(std::move(sample.points)),
      normals_(std::move(sample.normals)),
      index_(points_) {
  tree_normals_.reserve(points_.size());
  for (size_t i = 0; i < index_.size(); ++i)
    tree_normals_.push_back(normals_[index_.original_index(i)].cast<double>());
  BuildNeighbours(sample.area);
}

void PoseModel::BuildNeighbours(double area) {
  const std::vector<Eigen::Vector3d>& p = index_.points();
  const size_t n = p.size();
  if (n < 2) return;
  Eigen::Vector3d lo = p[0], hi = p[0];
  for (const auto& q : p) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (!(area > 0)) {  // a point cloud: its bounding box's surface stands in for its own
    const Eigen::Vector3d e = hi - lo;
    area = 2 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
  }
  // Three point spacings: about 28 neighbours on a flat patch. Wide enough that a query near
  // the surface is settled by its match's neighbourhood, small enough to scan cheaply.
  const double radius = 3 * std::sqrt(area / static_cast<double>(n));
  if (!(radius > 0) || !std::isfinite(radius)) return;
  const Eigen::Vector3d cells = ((hi - lo) / radius).array().floor() + 1;
  if (cells.maxCoeff() > (1 << 20)) return;  // a degenerate spread; the tree alone still works

  // Points bucketed in cubic cells of side `radius`, sorted by cell: a point's neighbours lie
  // in the 27 cells around its own.
  auto cell_of = [&](const Eigen::Vector3d& q) {
    const Eigen::Vector3d c = ((q - lo) / radius).array().floor();
    return Eigen::Vector3i(static_cast<int>(c.x()), static_cast<int>(c.y()),
                           static_cast<int>(c.z()));
  };
  auto key = [](int x, int y, int z) {
    return (static_cast<uint64_t>(z) << 42) | (static_cast<uint64_t>(y) << 21) |
           static_cast<uint64_t>(x);
  };
  std::vector<std::pair<uint64_t, uint32_t>> sorted(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_of(p[i]);
    sorted[i] = {key(c.x(), c.y(), c.z()), static_cast<uint32_t>(i)};
  }
  std::sort(sorted.begin(), sorted.end());
  const double radius_sq = radius * radius;
  neighbour_begin_.assign(1, 0);
  neighbour_begin_.reserve(n + 1);
  std::vector<std::pair<double, uint32_t>> row;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i c = cell_of(p[i]);
    row.clear();
    for (int z = std::max(c.z() - 1, 0); z <= c.z() + 1; ++z) {
      for (int y = std::max(c.y() - 1, 0); y <= c.y() + 1; ++y) {
        const int x0 = std::max(c.x() - 1, 0);
        // Cells (x0 .. x0 + 2, y, z) are one run of the sorted keys.
        auto it = std::lower_bound(sorted.begin(), sorted.end(),
                                   std::make_pair(key(x0, y, z), uint32_t{0}));
        const uint64_t end_key = key(c.x() + 1, y, z);
        for (; it != sorted.end() && it->first <= end_key; ++it) {
          const double d_sq = SquaredDistance(p[it->second], p[i]);
          if (it->second != i && d_sq <= radius_sq) row.emplace_back(std::sqrt(d_sq), it->second);
        }
      }
    }
    std::sort(row.begin(), row.end());  // nearest first: searches stop early (Nearest)
    for (const auto& [distance, j] : row) neighbours_.push_back({static_cast<float>(distance), j});
    neighbour_begin_.push_back(static_cast<uint32_t>(neighbours_.size()));
    if (neighbours_.size() > 200 * n) {  // far from uniform: not worth the memory
      neighbour_begin_.clear();
      neighbours_.clear();
      neighbours_.shrink_to_fit();
      return;
    }
  }
  neighbour_radius_ = radius;
}

double PoseModel::Nearest(const Eigen::Vector3d& query, size_t hint, double bound_sq,
                          size_t* nearest) const {
  constexpr int kMaxHops = 3;
  const std::vector<Eigen::Vector3d>& p = index_.points();
  size_t best = kNoPoint;
  double best_sq = std::numeric_limits<double>::infinity();
  if (hint < p.size() && neighbour_radius_ > 0) {
    // Slightly inside the radius, so rounding cannot admit a point just outside it.
    const double reach = neighbour_radius_ * (1 - 1e-9);
    size_t centre = hint;
    best = hint;
    best_sq = SquaredDistance(query, p[hint]);
    for (int hop = 0; hop < kMaxHops; ++hop) {
      // A point m closer to q than best has |m - centre| <= |m - q| + |q - centre| < limit: it
      // is a neighbour of centre nearer than limit, if limit is within the radius. Neighbours
      // come nearest first, so the scan stops at the first beyond limit (the margin covers
      // the float distances).
      const double to_centre = std::sqrt(SquaredDistance(query, p[centre]));
      double limit = to_centre + std::sqrt(best_sq);
      bool settled = false;
      for (uint32_t k = neighbour_begin_[centre]; k < neighbour_begin_[centre + 1]; ++k) {
        const Neighbour& m = neighbours_[k];
        if (m.distance > limit * (1 + 1e-6)) {
          settled = true;
          break;
        }
        const double d = SquaredDistance(query, p[m.index]);
        if (d < best_sq || (d == best_sq && m.index < best)) {
          best_sq = d;
          best = m.index;
          limit = to_centre + std::sqrt(best_sq);
        }
      }
      if (settled || limit <= reach) {
        if (best_sq < bound_sq) {
          *nearest = best;
          return best_sq;
        }
        *nearest = kNoPoint;
        return std::numeric_limits<double>::infinity();
      }
      if (best == centre) break;
      centre = best;
    }
  }
  size_t found = kNoPoint;
  double found_sq = bound_sq;
  if (best_sq < bound_sq) {
    found = best;  // a bound some point attains keeps the tree's answer exact
    found_sq = best_sq;
  }
  found_sq = index_.NearestSquaredDistance(query, found_sq, &found);
  *nearest = found;
  return found == kNoPoint ? std::numeric_limits<double>::infinity() : found_sq;
}

}  // namespace evalrun
