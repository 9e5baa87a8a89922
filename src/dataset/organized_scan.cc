#include "dataset/organized_scan.h"

#include <cmath>

#include <Eigen/Dense>

namespace evalrun {

size_t OrganizedScan::ValidCount() const {
  size_t n = 0;
  for (const auto& p : xyz) n += std::isfinite(p.z()) ? 1 : 0;
  return n;
}

namespace {

// Least squares of pixel = f * ratio + c over the valid points, one image axis.
bool FitAxis(const std::vector<double>& ratio, const std::vector<double>& pixel, double* f,
             double* c, double* sq_error) {
  const size_t n = ratio.size();
  double sr = 0, sp = 0, srr = 0, srp = 0;
  for (size_t i = 0; i < n; ++i) {
    sr += ratio[i];
    sp += pixel[i];
    srr += ratio[i] * ratio[i];
    srp += ratio[i] * pixel[i];
  }
  const double det = static_cast<double>(n) * srr - sr * sr;
  if (!(std::abs(det) > 1e-12)) return false;
  *f = (static_cast<double>(n) * srp - sr * sp) / det;
  *c = (sp - *f * sr) / static_cast<double>(n);
  *sq_error = 0;
  for (size_t i = 0; i < n; ++i) {
    const double e = *f * ratio[i] + *c - pixel[i];
    *sq_error += e * e;
  }
  return *f > 0;
}

}  // namespace

PinholeFit FitPinhole(const OrganizedScan& scan) {
  PinholeFit fit;
  std::vector<double> rx, ry, u, v;
  // Every 4th pixel in each direction is plenty for four unknowns.
  for (int y = 0; y < scan.height; y += 4)
    for (int x = 0; x < scan.width; x += 4) {
      const Eigen::Vector3f& p = scan.xyz[static_cast<size_t>(y) * scan.width + x];
      if (!std::isfinite(p.z()) || p.z() <= 0) continue;
      rx.push_back(p.x() / p.z());
      ry.push_back(p.y() / p.z());
      u.push_back(x);
      v.push_back(y);
    }
  if (rx.size() < 100) return fit;
  double ex = 0, ey = 0;
  if (!FitAxis(rx, u, &fit.fx, &fit.cx, &ex) || !FitAxis(ry, v, &fit.fy, &fit.cy, &ey)) return fit;
  fit.rms_px = std::sqrt((ex + ey) / static_cast<double>(rx.size()));
  fit.ok = fit.rms_px < 2.0;
  return fit;
}

}  // namespace evalrun
