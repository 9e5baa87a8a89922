#include "preprocess/segmentation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "preprocess/disjoint_sets.h"
#include "preprocess/pca.h"
#include "util/error.h"
#include "util/random.h"

namespace evalrun {
namespace {

// A uniform index in [0, n) from the raw 64-bit stream: the standard distributions are
// implementation-defined (util/random.h), this is the same everywhere; the modulo bias is
// below 2^-32 for any n the clouds have.
size_t DrawIndex(Rng& rng, size_t n) { return static_cast<size_t>(rng() % n); }

bool PlaneThrough(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  Plane* plane) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double norm = n.norm();
  // Nearly collinear samples give no reliable plane.
  if (!(norm > 1e-12 * std::max(1.0, (b - a).squaredNorm() + (c - a).squaredNorm()))) return false;
  plane->normal = n / norm;
  plane->offset = -plane->normal.dot(a);
  return true;
}

// Least-squares plane through the points within `threshold` of `plane`.
bool RefinePlane(const std::vector<Eigen::Vector3f>& points, double threshold, Plane* plane) {
  // Centred on a point on the plane, so the sums do not cancel.
  const Eigen::Vector3d origin = -plane->offset * plane->normal;
  pca_internal::CovarianceAccumulator acc;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    if (std::abs(plane->SignedDistance(q)) <= threshold) acc.Add(q - origin);
  }
  Eigen::Vector3d normal;
  if (acc.count() < 3 || !acc.LeastSpreadDirection(&normal)) return false;
  plane->normal = normal;
  plane->offset = -normal.dot(acc.Mean() + origin);
  return true;
}

}  // namespace

void SegmentationOptions::Check() const {
  try {
    plane.Check();
  } catch (const OptionError& e) {
    throw OptionError("plane." + e.key(), e.what());
  }
  try {
    clustering.Check();
  } catch (const OptionError& e) {
    throw OptionError("clustering." + e.key(), e.what());
  }
}

PlaneFit FitDominantPlane(const std::vector<Eigen::Vector3f>& points, const PlaneOptions& options) {
  EVALRUN_CHECK(points.size() >= 3, "FitDominantPlane needs at least 3 points");
  PlaneFit fit;
  Rng rng(options.seed);
  // The scoring subsample (with replacement: cheap and unbiased).
  const size_t m = std::min(points.size(), static_cast<size_t>(options.sample_points));
  std::vector<Eigen::Vector3d> sample(m);
  if (m == points.size()) {
    for (size_t i = 0; i < m; ++i) sample[i] = points[i].cast<double>();
  } else {
    for (size_t i = 0; i < m; ++i) sample[i] = points[DrawIndex(rng, points.size())].cast<double>();
  }
  const double threshold = options.distance_threshold;
  const double log_failure = std::log(1.0 - options.confidence);
  Plane best;
  size_t best_count = 0;
  double needed = options.max_iterations;
  int iteration = 0;
  for (; iteration < options.max_iterations && iteration < needed; ++iteration) {
    Plane candidate;
    const size_t a = DrawIndex(rng, m), b = DrawIndex(rng, m), c = DrawIndex(rng, m);
    if (a == b || b == c || a == c) continue;
    if (!PlaneThrough(sample[a], sample[b], sample[c], &candidate)) continue;
    size_t count = 0;
    for (const Eigen::Vector3d& p : sample)
      count += std::abs(candidate.SignedDistance(p)) <= threshold;
    if (count > best_count) {
      best_count = count;
      best = candidate;
      // Iterations after which a sample of 3 inliers was drawn with the wanted confidence.
      const double w = static_cast<double>(count) / m;
      const double all_inliers = w * w * w;
      needed =
          all_inliers >= 1.0 ? 0.0 : log_failure / std::log(std::max(1e-300, 1.0 - all_inliers));
    }
  }
  fit.iterations = iteration;
  if (best_count < 3) return fit;
  for (int round = 0; round < 2; ++round) {
    if (!RefinePlane(points, threshold, &best)) break;
  }
  if (best.offset < 0) {  // the camera on the positive side
    best.normal = -best.normal;
    best.offset = -best.offset;
  }
  std::vector<double> residuals;
  residuals.reserve(points.size());
  for (const Eigen::Vector3f& p : points) {
    const double r = std::abs(best.SignedDistance(p.cast<double>()));
    if (r <= threshold) residuals.push_back(r);
  }
  fit.plane = best;
  fit.inliers = residuals.size();
  if (!residuals.empty()) {
    const auto middle = residuals.begin() + residuals.size() / 2;
    std::nth_element(residuals.begin(), middle, residuals.end());
    fit.sigma = 1.4826 * *middle;  // median absolute residual of a zero-mean Gaussian
  }
  fit.removal_band =
      std::clamp(options.removal_sigmas * fit.sigma, options.min_removal_band, threshold);
  fit.found = static_cast<double>(fit.inliers) >=
                  options.min_inlier_fraction * static_cast<double>(points.size()) &&
              fit.inliers >= 3;
  return fit;
}

SceneSegmentation SegmentScene(const Cloud& cloud, const SegmentationOptions& options) {
  const size_t pixels = cloud.size();
  EVALRUN_CHECK(
      pixels == static_cast<size_t>(cloud.width) * cloud.height && cloud.rgb.size() == pixels,
      "cloud buffers do not match its size");
  SceneSegmentation out;
  out.mask.assign(pixels, 0);
  out.labels.assign(pixels, SceneSegmentation::kNone);
  const int w = cloud.width;
  const int x0 = cloud.x_begin, x1 = cloud.x_end, y0 = cloud.y_begin, y1 = cloud.y_end;
  if (cloud.valid_count == 0 || x0 >= x1 || y0 >= y1) return out;

  // Plane removal.
  std::vector<uint8_t> keep(pixels, 0);
  std::vector<Eigen::Vector3f> valid;
  valid.reserve(cloud.valid_count);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (cloud.IsValid(i)) {
        keep[i] = 1;
        valid.push_back(cloud.xyz[i]);
      }
    }
  }
  if (options.plane.enabled && valid.size() >= 3) {
    out.plane = FitDominantPlane(valid, options.plane);
    if (out.plane.found) {
      const Plane& plane = out.plane.plane;
      const double band = out.plane.removal_band;
      for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
          const size_t i = static_cast<size_t>(y) * w + x;
          if (!keep[i]) continue;
          const double s = plane.SignedDistance(cloud.xyz[i].cast<double>());
          if (std::abs(s) <= band || (options.plane.remove_below && s < 0)) {
            keep[i] = 0;
            out.labels[i] = SceneSegmentation::kPlane;
            ++out.plane_points;
          }
        }
      }
    }
  }

  // Organized Euclidean clustering of the rest.
  const int rw = x1 - x0, rh = y1 - y0;
  DisjointSets sets(static_cast<size_t>(rw) * rh);
  const float tolerance_sq =
      static_cast<float>(options.clustering.tolerance * options.clustering.tolerance);
  const auto linked = [&](size_t a, size_t b) {
    return keep[b] && (cloud.xyz[a] - cloud.xyz[b]).squaredNorm() < tolerance_sq;
  };
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!keep[i]) continue;
      const uint32_t ri = static_cast<uint32_t>((y - y0) * rw + (x - x0));
      // Forward neighbours only: each pair once.
      if (x + 1 < x1 && linked(i, i + 1)) sets.Union(ri, ri + 1);
      if (y + 1 < y1) {
        if (linked(i, i + w)) sets.Union(ri, ri + rw);
        if (x + 1 < x1 && linked(i, i + w + 1)) sets.Union(ri, ri + rw + 1);
        if (x > x0 && linked(i, i + w - 1)) sets.Union(ri, ri + rw - 1);
      }
    }
  }
  // Components by root, in order of their first pixel.
  std::vector<int32_t> component_of_root(static_cast<size_t>(rw) * rh, -1);
  struct Component {
    size_t points = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector2d pixel_sum = Eigen::Vector2d::Zero();
  };
  std::vector<Component> components;
  std::vector<int32_t> component_at(static_cast<size_t>(rw) * rh, -1);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!keep[i]) continue;
      const uint32_t ri = static_cast<uint32_t>((y - y0) * rw + (x - x0));
      const uint32_t root = sets.Find(ri);
      if (component_of_root[root] < 0) {
        component_of_root[root] = static_cast<int32_t>(components.size());
        components.emplace_back();
      }
      const int32_t c = component_of_root[root];
      component_at[ri] = c;
      Component& comp = components[c];
      ++comp.points;
      comp.sum += cloud.xyz[i].cast<double>();
      comp.pixel_sum += Eigen::Vector2d(x, y);
    }
  }
  std::vector<int32_t> order;
  for (size_t c = 0; c < components.size(); ++c) {
    if (components[c].points >= static_cast<size_t>(options.clustering.min_points)) {
      order.push_back(static_cast<int32_t>(c));
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
    return components[a].points > components[b].points;
  });
  std::vector<int32_t> label_of_component(components.size(), SceneSegmentation::kNone);
  for (size_t k = 0; k < order.size(); ++k) {
    const Component& comp = components[order[k]];
    SceneSegmentation::Cluster cluster;
    cluster.points = comp.points;
    cluster.centroid = comp.sum / static_cast<double>(comp.points);
    cluster.pixel_centroid = comp.pixel_sum / static_cast<double>(comp.points);
    out.clusters.push_back(cluster);
    label_of_component[order[k]] = static_cast<int32_t>(k);
  }

  // The object cluster.
  if (!out.clusters.empty()) {
    const Eigen::Vector2d centre(0.5 * (cloud.width - 1), 0.5 * (cloud.height - 1));
    int best = 0;
    for (int k = 1; k < static_cast<int>(out.clusters.size()); ++k) {
      const SceneSegmentation::Cluster& a = out.clusters[k];
      const SceneSegmentation::Cluster& b = out.clusters[best];
      bool better = false;
      switch (options.clustering.select) {
        case ClusteringOptions::Select::kLargest:
          break;  // clusters are sorted largest first
        case ClusteringOptions::Select::kNearestImageCentre:
          better =
              (a.pixel_centroid - centre).squaredNorm() < (b.pixel_centroid - centre).squaredNorm();
          break;
        case ClusteringOptions::Select::kNearestCamera:
          better = a.centroid.norm() < b.centroid.norm();
          break;
      }
      if (better) best = k;
    }
    out.selected = best;
  }
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const int32_t c = component_at[static_cast<size_t>((y - y0) * rw + (x - x0))];
      if (c < 0) continue;
      const int32_t label = label_of_component[c];
      out.labels[i] = label;
      if (label >= 0 && label == out.selected) out.mask[i] = 255;
    }
  }
  return out;
}

}  // namespace evalrun
