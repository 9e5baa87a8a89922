#include "dataset/primitives.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "util/error.h"

namespace evalrun {
namespace {

struct SurfacePoint {
  Eigen::Vector3d position;
  Eigen::Vector3d normal;
};

class MeshBuilder {
 public:
  int AddVertex(const SurfacePoint& point) {
    mesh_.positions.push_back(point.position.cast<float>());
    mesh_.normals.push_back(point.normal.normalized().cast<float>());
    return static_cast<int>(mesh_.positions.size()) - 1;
  }

  // Poles and apexes collapse a grid row to one point; those zero-area triangles are dropped.
  void AddTriangle(int a, int b, int c) {
    const auto& p = mesh_.positions;
    if (p[a] == p[b] || p[b] == p[c] || p[c] == p[a]) return;
    mesh_.triangles.emplace_back(a, b, c);
  }

  // A grid of (nu + 1) x (nv + 1) surface points (a wrapped direction reuses its first row
  // instead of repeating it). `surface(i, j)` must be such that d/di x d/dj points outward.
  template <typename Surface>
  void AddGrid(int nu, int nv, bool wrap_u, bool wrap_v, const Surface& surface) {
    const int rows = wrap_u ? nu : nu + 1;
    const int columns = wrap_v ? nv : nv + 1;
    const int base = static_cast<int>(mesh_.positions.size());
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < columns; ++j) AddVertex(surface(i, j));
    const auto index = [&](int i, int j) { return base + (i % rows) * columns + (j % columns); };
    for (int i = 0; i < nu; ++i) {
      for (int j = 0; j < nv; ++j) {
        const int a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1),
                  d = index(i, j + 1);
        AddTriangle(a, b, c);
        AddTriangle(a, c, d);
      }
    }
  }

  // Drops vertices no triangle uses (the collapsed rows of poles).
  Mesh Finish() {
    std::vector<int> remap(mesh_.positions.size(), -1);
    Mesh out;
    for (auto& t : mesh_.triangles) {
      for (int k = 0; k < 3; ++k) {
        int& target = remap[t[k]];
        if (target < 0) {
          target = static_cast<int>(out.positions.size());
          out.positions.push_back(mesh_.positions[t[k]]);
          out.normals.push_back(mesh_.normals[t[k]]);
        }
        t[k] = target;
      }
    }
    out.triangles = std::move(mesh_.triangles);
    return out;
  }

 private:
  Mesh mesh_;
};

// cos/sin of 2*pi*k/n, exact on the axes so poles collapse to one point and extents are exact.
std::pair<double, double> CosSinOfFraction(int k, int n) {
  const int quarter = n % 4 == 0 ? n / 4 : 0;
  if (quarter > 0 && k % quarter == 0) {
    switch ((k / quarter) % 4) {
      case 0:
        return {1.0, 0.0};
      case 1:
        return {0.0, 1.0};
      case 2:
        return {-1.0, 0.0};
      default:
        return {0.0, -1.0};
    }
  }
  const double angle = 2 * M_PI * k / n;
  return {std::cos(angle), std::sin(angle)};
}

Eigen::Vector3d Axis(int a) { return Eigen::Vector3d::Unit(a); }

// A flat disk at height z facing up (+z) or down, as a grid over (radius, angle).
void AddDisk(double radius, double z, bool facing_up, int segments, MeshBuilder* builder) {
  const Eigen::Vector3d normal(0, 0, facing_up ? 1 : -1);
  const auto point = [&](int ring, int k) {
    const auto [c, s] = CosSinOfFraction(k, segments);
    return SurfacePoint{Eigen::Vector3d(ring * radius * c, ring * radius * s, z), normal};
  };
  // d/dradius x d/dangle points up; swapping the parameters turns the disk over.
  if (facing_up) {
    builder->AddGrid(1, segments, false, true, point);
  } else {
    builder->AddGrid(segments, 1, true, false, [&](int k, int ring) { return point(ring, k); });
  }
}

}  // namespace

int ArcSegments(double radius, double angle, double max_sagitta, int multiple_of) {
  EVALRUN_CHECK(radius > 0 && angle > 0 && max_sagitta > 0 && multiple_of > 0, "bad arc");
  // A chord over angle a sits radius * (1 - cos(a / 2)) inside the arc.
  const double max_step =
      max_sagitta >= radius ? M_PI / 2 : 2 * std::acos(1 - max_sagitta / radius);
  int segments = std::max(3, static_cast<int>(std::ceil(angle / std::min(max_step, M_PI / 2))));
  segments = (segments + multiple_of - 1) / multiple_of * multiple_of;
  return segments;
}

Mesh MakeBox(const Eigen::Vector3d& extent) {
  MeshBuilder builder;
  const Eigen::Vector3d half = extent / 2;
  for (int a = 0; a < 3; ++a) {
    for (int sign : {1, -1}) {
      // U x V is the outward normal sign * e_a.
      Eigen::Vector3d u = Axis((a + 1) % 3), v = Axis((a + 2) % 3);
      if (sign < 0) std::swap(u, v);
      const Eigen::Vector3d normal = sign * Axis(a);
      const Eigen::Vector3d centre = sign * half[a] * Axis(a);
      const double half_u = half.dot(u), half_v = half.dot(v);
      builder.AddGrid(1, 1, false, false, [&](int i, int j) {
        return SurfacePoint{centre + (2 * i - 1) * half_u * u + (2 * j - 1) * half_v * v, normal};
      });
    }
  }
  return builder.Finish();
}

Mesh MakeRoundedBox(const Eigen::Vector3d& extent, double edge_radius, double max_chord_error) {
  EVALRUN_CHECK(edge_radius > 0 && 2 * edge_radius < extent.minCoeff(), "bad edge radius");
  const Eigen::Vector3d half = extent / 2;
  const Eigen::Vector3d inner = half - Eigen::Vector3d::Constant(edge_radius);
  // Each face of the outer box is gridded; a grid point p maps to q + r * (p - q) / |p - q|,
  // q = p clamped to the inner box. Along a rounded band each face covers 45 degrees of the
  // quarter turn, and offsets r * tan(angle) space the vertices evenly in angle. Corners curve
  // both ways, hence half the chord error per direction.
  const int band = ArcSegments(edge_radius, M_PI / 4, max_chord_error / 2);
  std::vector<double> offsets;  // signed distances beyond the inner box, metres
  for (int k = band; k >= 1; --k) offsets.push_back(-edge_radius * std::tan(M_PI / 4 * k / band));
  offsets.push_back(0);
  const size_t middle = offsets.size();  // the flat span from -inner to +inner
  for (int k = 0; k <= band; ++k) offsets.push_back(edge_radius * std::tan(M_PI / 4 * k / band));
  const auto node = [&](size_t index, double inner_half) {
    return index < middle ? -inner_half + offsets[index] : inner_half + offsets[index];
  };
  const int segments = static_cast<int>(offsets.size()) - 1;

  MeshBuilder builder;
  for (int a = 0; a < 3; ++a) {
    for (int sign : {1, -1}) {
      Eigen::Vector3d u = Axis((a + 1) % 3), v = Axis((a + 2) % 3);
      if (sign < 0) std::swap(u, v);
      const double inner_u = inner.dot(u), inner_v = inner.dot(v);
      builder.AddGrid(segments, segments, false, false, [&](int i, int j) {
        const Eigen::Vector3d outer =
            sign * half[a] * Axis(a) + node(i, inner_u) * u + node(j, inner_v) * v;
        const Eigen::Vector3d clamped = outer.cwiseMax(-inner).cwiseMin(inner);
        const Eigen::Vector3d normal = (outer - clamped).normalized();
        return SurfacePoint{clamped + edge_radius * normal, normal};
      });
    }
  }
  return builder.Finish();
}

Mesh MakeCylinder(double radius, double height, double max_chord_error) {
  // The side curves one way only, so a chord error equal to the sagitta.
  const int n = ArcSegments(radius, 2 * M_PI, max_chord_error, 4);
  MeshBuilder builder;
  builder.AddGrid(n, 1, true, false, [&](int k, int level) {
    const auto [c, s] = CosSinOfFraction(k, n);
    return SurfacePoint{Eigen::Vector3d(radius * c, radius * s, (level - 0.5) * height),
                        Eigen::Vector3d(c, s, 0)};
  });
  AddDisk(radius, height / 2, true, n, &builder);
  AddDisk(radius, -height / 2, false, n, &builder);
  return builder.Finish();
}

Mesh MakeCone(double radius, double height, double max_chord_error) {
  const int n = ArcSegments(radius, 2 * M_PI, max_chord_error, 4);
  const double slant = std::hypot(radius, height);
  MeshBuilder builder;
  // Normals are constant along each straight line from the base to the apex.
  builder.AddGrid(n, 1, true, false, [&](int k, int at_apex) {
    const auto [c, s] = CosSinOfFraction(k, n);
    const double r = at_apex ? 0.0 : radius;
    return SurfacePoint{Eigen::Vector3d(r * c, r * s, at_apex ? height / 2 : -height / 2),
                        Eigen::Vector3d(height * c, height * s, radius) / slant};
  });
  AddDisk(radius, -height / 2, false, n, &builder);
  return builder.Finish();
}

Mesh MakeSphere(double radius, double max_chord_error) {
  const int around = ArcSegments(radius, 2 * M_PI, max_chord_error / 2, 4);
  const int down = around / 2;  // even, so the equator is a row of vertices
  MeshBuilder builder;
  builder.AddGrid(down, around, false, true, [&](int i, int k) {
    // Polar angle from +z; doubling the index gives pi * i / down on the same exact-axis grid.
    const auto [cos_polar, sin_polar] = CosSinOfFraction(i, 2 * down);
    const auto [c, s] = CosSinOfFraction(k, around);
    const Eigen::Vector3d direction(sin_polar * c, sin_polar * s, cos_polar);
    return SurfacePoint{radius * direction, direction};
  });
  return builder.Finish();
}

Mesh MakeTorus(double major_radius, double minor_radius, double max_chord_error) {
  EVALRUN_CHECK(minor_radius < major_radius, "self-intersecting torus");
  const int around = ArcSegments(major_radius + minor_radius, 2 * M_PI, max_chord_error / 2, 4);
  const int tube = ArcSegments(minor_radius, 2 * M_PI, max_chord_error / 2, 4);
  MeshBuilder builder;
  builder.AddGrid(around, tube, true, true, [&](int i, int j) {
    const auto [c, s] = CosSinOfFraction(i, around);
    const auto [ct, st] = CosSinOfFraction(j, tube);
    const Eigen::Vector3d normal(ct * c, ct * s, st);
    const Eigen::Vector3d centre(major_radius * c, major_radius * s, 0);
    return SurfacePoint{centre + minor_radius * normal, normal};
  });
  return builder.Finish();
}

}  // namespace evalrun
