#pragma once

// Small shapes and poses shared by the metrics tests and benchmark.

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/pose.h"

namespace evalrun {
namespace test {

inline Eigen::Matrix3d Rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

// A cylinder about z: `rings` circles of `per_ring` points at heights symmetric about z = 0,
// each at angles 2 pi k / per_ring, plus both caps sampled on the same angles. The sample maps
// onto itself under turns by multiples of 2 pi / per_ring and under the half turn about x.
inline std::vector<Eigen::Vector3f> CylinderSurface(double radius, double half_height, int rings,
                                                    int per_ring) {
  std::vector<Eigen::Vector3f> points;
  for (int k = 0; k < per_ring; ++k) {
    const double a = 2.0 * M_PI * k / per_ring;
    for (int r = 0; r < rings; ++r) {
      const double z = -half_height + 2.0 * half_height * r / (rings - 1);
      points.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
    for (double cap : {-half_height, half_height})
      for (double f : {0.33, 0.66})
        points.emplace_back(f * radius * std::cos(a), f * radius * std::sin(a), cap);
  }
  return points;
}

// Uniform random points in a box of the given half extents.
inline std::vector<Eigen::Vector3f> RandomBox(int count, const Eigen::Vector3d& half,
                                              std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < count; ++i)
    points.emplace_back(half.x() * u(*rng), half.y() * u(*rng), half.z() * u(*rng));
  return points;
}

// A uniformly random rotation (normalised Gaussian quaternion).
inline Eigen::Matrix3d RandomRotation(std::mt19937* rng) {
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(*rng), n(*rng), n(*rng), n(*rng));
  return q.normalized().toRotationMatrix();
}

// A plausible camera-from-model pose: random rotation, object 0.6 .. 1 m in front.
inline Pose RandomPose(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-0.1, 0.1), depth(0.6, 1.0);
  return Pose(RandomRotation(rng), Eigen::Vector3d(u(*rng), u(*rng), depth(*rng)));
}

}  // namespace test
}  // namespace evalrun
