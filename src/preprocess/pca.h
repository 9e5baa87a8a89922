#pragma once

// Small PCA helpers shared by normal estimation and plane fitting (src/preprocess only).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace evalrun::pca_internal {

// The unit eigenvector of the smallest eigenvalue of the symmetric positive semi-definite
// 3x3 matrix [xx xy xz; xy yy yz; xz yz zz]: the smallest root of the characteristic cubic by
// Newton's method from 0, then the longest cross product of two rows of C - lambda I. From
// the left of the smallest root the cubic is increasing and concave, so the iterates rise
// monotonically onto it; a surface patch has a smallest eigenvalue far below the others and
// takes 2-4 steps, several times cheaper than the closed form (acos, cos) per pixel. False
// when the direction is not defined: a zero matrix, or the two smallest eigenvalues (nearly)
// equal, i.e. points on a line or a single point.
inline bool LeastSpreadDirection(double xx, double xy, double xz, double yy, double yz, double zz,
                                 Eigen::Vector3d* direction) {
  // lambda^3 - a lambda^2 + b lambda - c; the tolerances are relative to the trace a.
  const double a = xx + yy + zz;
  if (!(a > 0) || !std::isfinite(a)) return false;
  const double b = xx * yy + xx * zz + yy * zz - xy * xy - xz * xz - yz * yz;
  const double c = xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz);
  double smallest = 0;
  for (int i = 0; i < 32; ++i) {
    const double q = ((smallest - a) * smallest + b) * smallest - c;
    const double slope = (3.0 * smallest - 2.0 * a) * smallest + b;
    if (!(slope > 0)) break;  // a double root: degenerate, caught below
    const double step = q / slope;
    smallest -= step;
    if (std::abs(step) <= 1e-10 * a) break;
  }
  // The other two from the deflated quadratic.
  const double sum = a - smallest, product = b - smallest * sum;
  const double root = std::sqrt(std::max(0.0, sum * sum - 4.0 * product));
  const double middle = 0.5 * (sum - root), largest = 0.5 * (sum + root);
  if (!(middle - smallest > 1e-6 * largest)) return false;
  const Eigen::Vector3d r0(xx - smallest, xy, xz), r1(xy, yy - smallest, yz),
      r2(xz, yz, zz - smallest);
  const Eigen::Vector3d c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Eigen::Vector3d& best = n01 >= n02 ? (n01 >= n12 ? c01 : c12) : (n02 >= n12 ? c02 : c12);
  const double norm = std::sqrt(std::max({n01, n02, n12}));
  if (!(norm > 0)) return false;
  *direction = best / norm;
  return true;
}

// Accumulates points (best already centred near their mean) for a covariance.
class CovarianceAccumulator {
 public:
  void Add(const Eigen::Vector3d& p) {
    ++n_;
    sum_ += p;
    xx_ += p.x() * p.x();
    xy_ += p.x() * p.y();
    xz_ += p.x() * p.z();
    yy_ += p.y() * p.y();
    yz_ += p.y() * p.z();
    zz_ += p.z() * p.z();
  }
  size_t count() const { return n_; }
  Eigen::Vector3d Mean() const { return n_ > 0 ? Eigen::Vector3d(sum_ / n_) : sum_; }
  bool LeastSpreadDirection(Eigen::Vector3d* direction) const {
    if (n_ == 0) return false;
    const Eigen::Vector3d m = Mean();
    const double inv = 1.0 / n_;
    return pca_internal::LeastSpreadDirection(
        xx_ * inv - m.x() * m.x(), xy_ * inv - m.x() * m.y(), xz_ * inv - m.x() * m.z(),
        yy_ * inv - m.y() * m.y(), yz_ * inv - m.y() * m.z(), zz_ * inv - m.z() * m.z(), direction);
  }

 private:
  size_t n_ = 0;
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  double xx_ = 0, xy_ = 0, xz_ = 0, yy_ = 0, yz_ = 0, zz_ = 0;
};

}  // namespace evalrun::pca_internal
