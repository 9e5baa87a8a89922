#include "geometry/view_sampling.h"

#include <cmath>

#include "geometry/angles.h"

namespace evalrun {
namespace {}

Pose CamFromModelForView(const ViewPoint& view) {
  const double ce = std::cos(view.elevation), se = std::sin(view.elevation);
  const double ca = std::cos(view.azimuth), sa = std::sin(view.azimuth);
  const Eigen::Vector3d eye_in_model = view.distance * Eigen::Vector3d(ce * ca, ce * sa, se);
  const Eigen::Vector3d forward = -eye_in_model.normalized();  // camera z in model coordinates
  // Camera x (image right) is horizontal; at the poles the azimuth alone fixes it.
  Eigen::Vector3d right(-sa, ca, 0.0);
  right = (right - right.dot(forward) * forward).normalized();
  const Eigen::Vector3d down = forward.cross(right);  // camera y: image down
  Eigen::Matrix3d model_from_cam_rotation;
  model_from_cam_rotation.col(0) = right;
  model_from_cam_rotation.col(1) = down;
  model_from_cam_rotation.col(2) = forward;
  const Eigen::Matrix3d roll =
      Eigen::AngleAxisd(view.roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Roll turns the camera about its own z axis, so it acts on the camera side.
  const Eigen::Matrix3d cam_from_model_rotation =
      roll.transpose() * model_from_cam_rotation.transpose();
  return Pose(cam_from_model_rotation, -(cam_from_model_rotation * eye_in_model));
}

std::vector<ViewPoint> GridViews(const GridViewOptions& options) {
  std::vector<ViewPoint> views;
  const int azimuth_count = static_cast<int>(std::lround(360.0 / options.azimuth_step_deg));
  for (int e = 0; e < options.elevation_count; ++e) {
    const double elevation = DegToRad(options.first_elevation_deg + e * options.elevation_step_deg);
    for (int a = 0; a < azimuth_count; ++a) {
      views.push_back({DegToRad(a * options.azimuth_step_deg), elevation, options.distance, 0});
    }
  }
  return views;
}

std::vector<ViewPoint> FibonacciViews(int count, double distance, double min_elevation_rad) {
  std::vector<ViewPoint> views;
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;  // cell centres, never exactly a pole
    const double elevation = std::asin(z);
    if (elevation < min_elevation_rad) continue;
    views.push_back({std::fmod(i * golden_angle, 2 * M_PI), elevation, distance, 0});
  }
  return views;
}

std::vector<ViewPoint> RandomViews(int count, const RandomViewRanges& r, Rng& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double sin_min = std::sin(r.elevation_min), sin_max = std::sin(r.elevation_max);
  std::vector<ViewPoint> views;
  views.reserve(count);
  for (int i = 0; i < count; ++i) {
    ViewPoint v;
    v.azimuth = r.azimuth_min + unit(rng) * (r.azimuth_max - r.azimuth_min);
    v.elevation = std::asin(sin_min + unit(rng) * (sin_max - sin_min));
    v.roll = r.roll_min + unit(rng) * (r.roll_max - r.roll_min);
    v.distance = r.distance_min + unit(rng) * (r.distance_max - r.distance_min);
    views.push_back(v);
  }
  return views;
}

}  // namespace evalrun
