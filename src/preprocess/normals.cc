#include "preprocess/normals.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "preprocess/neighbour_grid.h"
#include "preprocess/pca.h"
#include "util/error.h"

namespace evalrun {
namespace {

// Sums over a pixel set, coordinates relative to a reference point: count, first and second
// moments. Doubles: windows are differences of image-wide sums, which floats would cancel.
struct Moments {
  double n, x, y, z, xx, xy, xz, yy, yz, zz;
};

// Per-thread scratch buffers, kept between calls: a first-touched page costs ~10 us here
// (BUILD-NOTES.md), more than the whole estimation of a small object.
struct Scratch {
  std::vector<uint8_t> active;    // rect-sized: the pixel is masked and has a point
  std::vector<uint8_t> distance;  // chessboard distance to the nearest depth edge, capped
  std::vector<Moments> integral;  // ring of integral-image rows
};

Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

// Chessboard distance transform in two raster passes (exact for the L-infinity metric).
void DistanceToEdges(int w, int h, uint8_t cap, std::vector<uint8_t>* distance) {
  uint8_t* d = distance->data();
  const auto relax = [cap](uint8_t current, uint8_t neighbour) {
    const int via = std::min<int>(neighbour + 1, cap);
    return static_cast<uint8_t>(std::min<int>(current, via));
  };
  for (int y = 0; y < h; ++y) {
    uint8_t* row = d + static_cast<size_t>(y) * w;
    const uint8_t* above = y > 0 ? row - w : nullptr;
    for (int x = 0; x < w; ++x) {
      uint8_t v = row[x];
      if (v == 0) continue;
      if (x > 0) v = relax(v, row[x - 1]);
      if (above != nullptr) {
        v = relax(v, above[x]);
        if (x > 0) v = relax(v, above[x - 1]);
        if (x + 1 < w) v = relax(v, above[x + 1]);
      }
      row[x] = v;
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    uint8_t* row = d + static_cast<size_t>(y) * w;
    const uint8_t* below = y + 1 < h ? row + w : nullptr;
    for (int x = w - 1; x >= 0; --x) {
      uint8_t v = row[x];
      if (v == 0) continue;
      if (x + 1 < w) v = relax(v, row[x + 1]);
      if (below != nullptr) {
        v = relax(v, below[x]);
        if (x > 0) v = relax(v, below[x - 1]);
        if (x + 1 < w) v = relax(v, below[x + 1]);
      }
      row[x] = v;
    }
  }
}

}  // namespace

void OrientNormalsTowards(const Eigen::Vector3f& viewpoint, PointSet* points) {
  EVALRUN_CHECK(points->normals.size() == points->xyz.size(), "orienting normals of no normals");
  for (size_t i = 0; i < points->size(); ++i) {
    Eigen::Vector3f& n = points->normals[i];
    if (n.dot(viewpoint - points->xyz[i]) < 0) n = -n;
  }
}

PointSet ExtractPointsWithNormals(const Cloud& cloud, const std::vector<uint8_t>& mask,
                                  const Intrinsics& intrinsics, const NormalOptions& options,
                                  NormalStats* stats) {
  options.Check();  // the window bounds size the distance map's 8-bit cap and the ring
  EVALRUN_CHECK(mask.empty() || mask.size() == cloud.size(), "mask and cloud differ in size");
  EVALRUN_CHECK(cloud.xyz.size() == static_cast<size_t>(cloud.width) * cloud.height &&
                    cloud.rgb.size() == cloud.xyz.size(),
                "cloud buffers do not match its size");
  const int cloud_w = cloud.width;
  const auto active_at = [&](size_t i) {
    return (mask.empty() || mask[i] != 0) && cloud.IsValid(i);
  };

  // The tight rectangle of active pixels, inside the cloud's own.
  int x0 = cloud.x_end, x1 = cloud.x_begin, y0 = cloud.y_end, y1 = cloud.y_begin;
  size_t input = 0;
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  for (int y = cloud.y_begin; y < cloud.y_end; ++y) {
    for (int x = cloud.x_begin; x < cloud.x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * cloud_w + x;
      if (!active_at(i)) continue;
      if (input == 0) reference = cloud.xyz[i].cast<double>();
      ++input;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x + 1);
      y0 = std::min(y0, y);
      y1 = y + 1;
    }
  }
  PointSet out;
  NormalStats local;
  local.input_points = input;
  if (input == 0) {
    if (stats != nullptr) *stats = local;
    return out;
  }
  out.xyz.reserve(input);
  out.rgb.reserve(input);
  out.normals.reserve(input);

  const int w = x1 - x0, h = y1 - y0;
  const size_t rect_pixels = static_cast<size_t>(w) * h;
  Scratch& scratch = ThreadScratch();
  scratch.active.resize(rect_pixels);
  scratch.distance.resize(rect_pixels);
  const auto cloud_index = [&](int x, int y) {  // rect coordinates to cloud index
    return static_cast<size_t>(y + y0) * cloud_w + (x + x0);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      scratch.active[static_cast<size_t>(y) * w + x] = active_at(cloud_index(x, y)) ? 1 : 0;
    }
  }

  // Depth edges: both pixels of a neighbouring pair whose depths jump.
  const float jump = static_cast<float>(options.max_depth_change);
  const int max_window = options.max_window;
  const uint8_t cap = static_cast<uint8_t>(max_window + 1);
  // Seeds of the distance transform: depth edges (below) and, for symmetric windows, the
  // pixels without a masked point.
  for (size_t i = 0; i < rect_pixels; ++i) {
    scratch.distance[i] = options.symmetric_windows && !scratch.active[i] ? 0 : cap;
  }
  const auto z_at = [&](int x, int y) { return cloud.xyz[cloud_index(x, y)].z(); };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!scratch.active[i]) continue;
      const float z = z_at(x, y);
      if (x + 1 < w && scratch.active[i + 1]) {
        const float zr = z_at(x + 1, y);
        if (std::abs(z - zr) > jump * std::min(z, zr))
          scratch.distance[i] = scratch.distance[i + 1] = 0;
      }
      if (y + 1 < h && scratch.active[i + w]) {
        const float zd = z_at(x, y + 1);
        if (std::abs(z - zd) > jump * std::min(z, zd))
          scratch.distance[i] = scratch.distance[i + w] = 0;
      }
    }
  }
  DistanceToEdges(w, h, cap, &scratch.distance);

  // Integral rows in a ring: output row y reads integral rows y - r and y + r + 1 with
  // r <= max_window, so 2 * max_window + 2 rows suffice and stay in cache.
  const int ring = 2 * max_window + 2;
  const size_t row_len = static_cast<size_t>(w) + 1;
  scratch.integral.resize(ring * row_len);
  const auto integral_row = [&](int j) { return scratch.integral.data() + (j % ring) * row_len; };
  std::fill_n(integral_row(0), row_len, Moments{});
  int rows_built = 0;  // integral rows 0..rows_built are valid
  const auto build_up_to = [&](int j_max) {
    for (; rows_built < j_max; ++rows_built) {
      const int y = rows_built;  // image row added by the next integral row
      const Moments* prev = integral_row(y);
      Moments* next = integral_row(y + 1);
      Moments acc{};
      next[0] = Moments{};
      const uint8_t* active = scratch.active.data() + static_cast<size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        if (active[x]) {
          const Eigen::Vector3d p = cloud.xyz[cloud_index(x, y)].cast<double>() - reference;
          acc.n += 1;
          acc.x += p.x();
          acc.y += p.y();
          acc.z += p.z();
          acc.xx += p.x() * p.x();
          acc.xy += p.x() * p.y();
          acc.xz += p.x() * p.z();
          acc.yy += p.y() * p.y();
          acc.yz += p.y() * p.z();
          acc.zz += p.z() * p.z();
        }
        const Moments& a = prev[x + 1];
        Moments& b = next[x + 1];
        b.n = a.n + acc.n;
        b.x = a.x + acc.x;
        b.y = a.y + acc.y;
        b.z = a.z + acc.z;
        b.xx = a.xx + acc.xx;
        b.xy = a.xy + acc.xy;
        b.xz = a.xz + acc.xz;
        b.yy = a.yy + acc.yy;
        b.yz = a.yz + acc.yz;
        b.zz = a.zz + acc.zz;
      }
    }
  };

  const double pixels_per_metre = options.radius * intrinsics.fx;
  const int min_window = options.min_window;
  for (int y = 0; y < h; ++y) {
    build_up_to(std::min(h, y + max_window + 1));
    for (int x = 0; x < w; ++x) {
      const size_t ri = static_cast<size_t>(y) * w + x;
      if (!scratch.active[ri]) continue;
      const size_t ci = cloud_index(x, y);
      const Eigen::Vector3f& point = cloud.xyz[ci];
      // z > 0: rounding by truncation of x + 0.5 (std::lround is a library call).
      const int wanted =
          std::clamp(static_cast<int>(pixels_per_metre / point.z() + 0.5), min_window, max_window);
      // A window of half-side r holds no seed pixel when r < distance; pixels beyond the
      // rectangle have no point, so for symmetric windows it bounds the distance too.
      int distance = scratch.distance[ri];
      if (options.symmetric_windows) {
        distance = std::min({distance, x + 1, y + 1, w - x, h - y});
      }
      const int r = std::min(wanted, distance - 1);
      Eigen::Vector3d normal;
      bool ok = false;
      if (r >= min_window) {
        const int ja = std::max(0, y - r), jb = std::min(h, y + r + 1);
        const int ia = std::max(0, x - r), ib = std::min(w, x + r + 1);
        const Moments* ra = integral_row(ja);
        const Moments* rb = integral_row(jb);
        const Moments &a = ra[ia], &b = ra[ib], &c = rb[ia], &d = rb[ib];
        const auto sum = [&](double Moments::*f) { return d.*f - c.*f - b.*f + a.*f; };
        const double n = sum(&Moments::n);
        if (n >= 3) {
          const double inv = 1.0 / n;
          const double mx = sum(&Moments::x) * inv, my = sum(&Moments::y) * inv,
                       mz = sum(&Moments::z) * inv;
          ok = pca_internal::LeastSpreadDirection(
              sum(&Moments::xx) * inv - mx * mx, sum(&Moments::xy) * inv - mx * my,
              sum(&Moments::xz) * inv - mx * mz, sum(&Moments::yy) * inv - my * my,
              sum(&Moments::yz) * inv - my * mz, sum(&Moments::zz) * inv - mz * mz, &normal);
        }
      } else {
        // On or beside an edge: the depth-consistent 3x3 neighbours, centred on the point.
        ++local.edge_points;
        pca_internal::CovarianceAccumulator acc;
        const float z = point.z();
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
            if (!scratch.active[static_cast<size_t>(yy) * w + xx]) continue;
            const Eigen::Vector3f& q = cloud.xyz[cloud_index(xx, yy)];
            if (std::abs(q.z() - z) > jump * std::min(q.z(), z)) continue;
            acc.Add((q - point).cast<double>());
          }
        }
        ok = acc.count() >= 3 && acc.LeastSpreadDirection(&normal);
      }
      if (!ok) {
        ++local.dropped_points;
        continue;
      }
      Eigen::Vector3f n = normal.cast<float>();
      if (n.dot(point) > 0) n = -n;  // towards the camera at the origin
      out.xyz.push_back(point);
      out.rgb.push_back(cloud.rgb[ci]);
      out.normals.push_back(n);
    }
  }
  local.output_points = out.size();
  if (stats != nullptr) *stats = local;
  return out;
}

void EstimateNormals(const NormalOptions& options, PointSet* points, NormalStats* stats) {
  EVALRUN_CHECK(points != nullptr, "EstimateNormals needs points");
  using preprocess_internal::Neighbour;
  using preprocess_internal::NeighbourGrid;
  NormalStats local;
  local.input_points = points->size();
  for (const Eigen::Vector3f& p : points->xyz) {
    EVALRUN_CHECK(p.allFinite(), "EstimateNormals needs finite points");
  }
  const bool knn = options.search == NormalOptions::Search::kKnn;
  const float radius = static_cast<float>(options.search_radius);
  const NeighbourGrid grid(points->xyz,
                           knn ? NeighbourGrid::CellSizeForKnn(points->xyz, options.k) : radius);
  PointSet out;
  out.viewpoint = points->viewpoint;
  const bool has_rgb = points->rgb.size() == points->size();
  std::vector<Neighbour> nearest;
  for (size_t i = 0; i < points->size(); ++i) {
    const Eigen::Vector3f& p = points->xyz[i];
    // Centred on the query point, so the sums do not cancel (PCL's NormalEstimation: PCA of
    // the neighbourhood, the point itself included).
    pca_internal::CovarianceAccumulator acc;
    if (knn) {
      grid.Nearest(p, static_cast<size_t>(options.k), &nearest);
      for (const Neighbour& n : nearest) acc.Add((points->xyz[n.index] - p).cast<double>());
    } else {
      grid.ForEachWithin(p, radius,
                         [&](uint32_t j, float) { acc.Add((points->xyz[j] - p).cast<double>()); });
    }
    Eigen::Vector3d normal;
    if (acc.count() < 3 || !acc.LeastSpreadDirection(&normal)) {
      ++local.dropped_points;
      continue;
    }
    Eigen::Vector3f n = normal.cast<float>();
    if (n.dot(out.viewpoint - p) < 0) n = -n;
    out.xyz.push_back(p);
    if (has_rgb) out.rgb.push_back(points->rgb[i]);
    out.normals.push_back(n);
  }
  local.output_points = out.size();
  *points = std::move(out);
  if (stats != nullptr) *stats = local;
}

}  // namespace evalrun
