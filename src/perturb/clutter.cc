#include "perturb/clutter.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "config/check.h"
#include "perturb/view_utils.h"

namespace evalrun {

using perturb_internal::PixelRect;

namespace {

void CheckInterval(const char* key, const std::vector<double>& range, double min, double max) {
  if (range.size() != 2 || range[0] > range[1] || range[0] < min || range[1] > max)
    throw OptionError(
        key, fmt::format("expected [min, max] with {} <= min <= max <= {}, found [{}]", min, max,
                         fmt::join(range, ", ")));
}

// One distractor in the camera frame: a sphere (radius) or a box (half extents, rotation).
struct Distractor {
  bool sphere = true;
  Eigen::Vector3d centre;
  double radius = 0;  // sphere radius, or the box's bounding radius
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cam_from_box = Eigen::Matrix3d::Identity();
  Eigen::Vector3d colour;  // 0..255
};

// Nearest hit of the ray t * d (t > 0, from the camera centre) and its outward normal.
bool Intersect(const Distractor& s, const Eigen::Vector3d& d, double* t, Eigen::Vector3d* normal) {
  if (s.sphere) {
    const double b = d.dot(s.centre), c = s.centre.squaredNorm() - s.radius * s.radius;
    const double disc = b * b - d.squaredNorm() * c;
    if (disc < 0) return false;
    *t = (b - std::sqrt(disc)) / d.squaredNorm();
    if (*t <= 0) return false;
    *normal = (*t * d - s.centre).normalized();
    return true;
  }
  // Slabs in the box frame.
  const Eigen::Vector3d origin = s.cam_from_box.transpose() * (-s.centre);
  const Eigen::Vector3d dir = s.cam_from_box.transpose() * d;
  double t_near = -1e300, t_far = 1e300;
  int axis = 0;
  double sign = 1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (std::abs(origin[a]) > s.half[a]) return false;
      continue;
    }
    double t0 = (-s.half[a] - origin[a]) / dir[a], t1 = (s.half[a] - origin[a]) / dir[a];
    double entering_sign = -1;
    if (t0 > t1) {
      std::swap(t0, t1);
      entering_sign = 1;
    }
    if (t0 > t_near) {
      t_near = t0;
      axis = a;
      sign = entering_sign;
    }
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far || t_near <= 0) return false;
  *t = t_near;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  *normal = s.cam_from_box * n;
  return true;
}

}  // namespace

void ClutterOptions::Check() const {
  CheckRange("count", count, 0, 100);
  CheckInterval("size_m", size_m, 1e-3, 10);
  CheckInterval("offset", offset, 0, 100);
  CheckInterval("depth_offset_m", depth_offset_m, -10, 10);
  CheckRange("color_jitter", color_jitter, 0, 1);
  CheckRange("ambient", ambient, 0, 1);
}

void Clutter::Apply(RenderedView* view, PerturbationRecord* record, Rng& rng) const {
  perturb_internal::CheckViewShape(*view, kType);
  const int width = view->width(), height = view->height();
  const Intrinsics& k = view->intrinsics;
  // The object's image centre, radius and median depth.
  std::vector<float> depths;
  double sx = 0, sy = 0;
  int x_lo = width, x_hi = -1, y_lo = height, y_hi = -1;
  for (int y = view->y_begin; y < view->y_end; ++y)
    for (int x = view->x_begin; x < view->x_end; ++x) {
      const size_t i = static_cast<size_t>(y) * width + x;
      if (view->mask[i] == 0 || view->depth[i] <= 0) continue;
      depths.push_back(view->depth[i]);
      sx += x;
      sy += y;
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
      y_lo = std::min(y_lo, y);
      y_hi = std::max(y_hi, y);
    }
  // The draws come first, always the same number, so a sweep over options keeps the others'.
  std::vector<Distractor> distractors(static_cast<size_t>(options_.count));
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> normal;
  std::vector<std::array<double, 10>> draws(distractors.size());
  for (auto& d : draws)
    for (double& value : d) value = unit(rng);
  std::vector<Eigen::Quaterniond> turns;
  for (size_t i = 0; i < distractors.size(); ++i)
    turns.push_back(Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)));
  record->Set("pixels", 0);
  record->Set("hidden", 0);
  if (depths.empty() || distractors.empty()) return;

  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double depth = depths[depths.size() / 2];
  const double cx = sx / static_cast<double>(depths.size()),
               cy = sy / static_cast<double>(depths.size());
  const double object_radius_px = 0.5 * std::hypot(x_hi - x_lo + 1, y_hi - y_lo + 1);
  auto lerp = [](const std::vector<double>& range, double u) {
    return range[0] + u * (range[1] - range[0]);
  };
  for (size_t i = 0; i < distractors.size(); ++i) {
    Distractor& s = distractors[i];
    const auto& u = draws[i];
    s.sphere = options_.shape == ClutterOptions::Shape::kSphere ||
               (options_.shape == ClutterOptions::Shape::kRandom && u[0] < 0.5);
    const double size = lerp(options_.size_m, u[1]);
    const double z = std::max(0.1, depth + lerp(options_.depth_offset_m, u[2]));
    if (s.sphere) {
      s.radius = size / 2;
    } else {
      // Sides: the largest `size`, the others 40..100 % of it.
      s.half = 0.5 * size * Eigen::Vector3d(1, 0.4 + 0.6 * u[6], 0.4 + 0.6 * u[7]);
      s.radius = s.half.norm();
      s.cam_from_box = turns[i].norm() > 1e-9 ? turns[i].normalized().toRotationMatrix()
                                              : Eigen::Matrix3d::Identity();
    }
    const double radius_px = k.fx * s.radius / z;
    const double angle = 2 * M_PI * u[3];
    const double reach = lerp(options_.offset, u[4]) * object_radius_px + radius_px;
    const double px = cx + reach * std::cos(angle), py = cy + reach * std::sin(angle);
    s.centre = Eigen::Vector3d((px - k.cx) / k.fx * z, (py - k.cy) / k.fy * z, z);
    const double channel_draws[3] = {u[5], u[8], u[9]};
    for (int c = 0; c < 3; ++c)
      s.colour[c] = std::clamp(
          options_.color[c] * (1 + options_.color_jitter * (2 * channel_draws[c] - 1)), 0.0, 255.0);
  }

  size_t drawn = 0, hidden = 0;
  std::vector<bool> painted(view->depth.size(), false);  // a pixel counts once in "pixels"
  PixelRect rect = perturb_internal::RectOf(*view);
  for (const Distractor& s : distractors) {
    // The distractor's image footprint: its bounding sphere's projection, generously.
    const double z_near = std::max(0.05, s.centre.z() - s.radius);
    const double r_px = k.fx * s.radius / z_near + 2;
    const double u0 = k.fx * s.centre.x() / s.centre.z() + k.cx,
                 v0 = k.fy * s.centre.y() / s.centre.z() + k.cy;
    const int xa = std::max(0, static_cast<int>(std::floor(u0 - r_px)));
    const int xb = std::min(width, static_cast<int>(std::ceil(u0 + r_px)) + 1);
    const int ya = std::max(0, static_cast<int>(std::floor(v0 - r_px)));
    const int yb = std::min(height, static_cast<int>(std::ceil(v0 + r_px)) + 1);
    for (int y = ya; y < yb; ++y)
      for (int x = xa; x < xb; ++x) {
        const Eigen::Vector3d ray((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
        double t;
        Eigen::Vector3d n;
        if (!Intersect(s, ray, &t, &n)) continue;
        const size_t i = static_cast<size_t>(y) * width + x;
        const float z = static_cast<float>(t);  // ray has z = 1: t is the depth
        if (view->depth[i] > 0 && view->depth[i] <= z) continue;
        view->depth[i] = z;
        const double shade =
            options_.ambient + (1 - options_.ambient) * std::max(0.0, -n.dot(ray.normalized()));
        for (int c = 0; c < 3; ++c)
          view->rgb[3 * i + c] =
              static_cast<uint8_t>(std::lround(std::min(255.0, s.colour[c] * shade)));
        if (view->mask[i] != 0) ++hidden;
        view->mask[i] = 0;
        if (!painted[i]) ++drawn;
        painted[i] = true;
        rect = perturb_internal::Union(rect, PixelRect{x, x + 1, y, y + 1});
      }
  }
  perturb_internal::SetRect(rect, view);
  record->Set("pixels", static_cast<double>(drawn));
  record->Set("hidden", static_cast<double>(hidden));
}

}  // namespace evalrun
