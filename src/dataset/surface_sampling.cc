#include "dataset/surface_sampling.h"

#include <algorithm>
#include <cmath>

namespace evalrun {

double SampleSurface(const Mesh& mesh, size_t count, Rng* rng, std::vector<SurfaceSample>* out) {
  const auto& p = mesh.positions;
  std::vector<double> cumulative;  // running total of triangle areas
  cumulative.reserve(mesh.triangles.size());
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = p[t[0]].cast<double>(), b = p[t[1]].cast<double>(),
                          c = p[t[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative.push_back(total);
  }
  if (!(total > 0)) return 0;
  const bool smooth = mesh.normals.size() == p.size();
  out->reserve(out->size() + count);
  for (size_t i = 0; i < count; ++i) {
    const double pick = Uniform01(rng) * total;
    const size_t k = std::min<size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        cumulative.size() - 1);
    const Eigen::Vector3i& t = mesh.triangles[k];
    const double r1 = std::sqrt(Uniform01(rng)), r2 = Uniform01(rng);
    SurfaceSample sample;
    sample.triangle = static_cast<uint32_t>(k);
    sample.wa = 1 - r1;
    sample.wb = r1 * (1 - r2);
    sample.wc = r1 * r2;
    const Eigen::Vector3d a = p[t[0]].cast<double>(), b = p[t[1]].cast<double>(),
                          c = p[t[2]].cast<double>();
    sample.point = (sample.wa * a + sample.wb * b + sample.wc * c).cast<float>();
    Eigen::Vector3d n = (b - a).cross(c - a).normalized();  // outward: CCW winding
    if (smooth) {
      // Interpolated vertex normals follow curved surfaces the triangles only approximate.
      const Eigen::Vector3d s = sample.wa * mesh.normals[t[0]].cast<double>() +
                                sample.wb * mesh.normals[t[1]].cast<double>() +
                                sample.wc * mesh.normals[t[2]].cast<double>();
      if (s.norm() > 1e-6) n = s.normalized();
    }
    sample.normal = n.cast<float>();
    out->push_back(sample);
  }
  return total;
}

}  // namespace evalrun
