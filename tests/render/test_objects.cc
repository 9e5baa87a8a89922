#include "render/test_objects.h"

#include <cmath>
#include <string>

#include "dataset/catalog.h"

namespace evalrun::testing {
namespace {

// Appends a square face centred at `centre` with outward normal n = a x b.
void AddFace(const Eigen::Vector3f& centre, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
             float half, bool with_normals, Mesh* mesh) {
  const int first = static_cast<int>(mesh->positions.size());
  const Eigen::Vector3f n = a.cross(b);
  const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};  // counter-clockwise
  for (const auto& c : corners) {
    mesh->positions.push_back(centre + half * (c[0] * a + c[1] * b));
    if (with_normals) mesh->normals.push_back(n);
  }
  mesh->triangles.emplace_back(first, first + 1, first + 2);
  mesh->triangles.emplace_back(first, first + 2, first + 3);
}

}  // namespace

ObjectModel MakeSphere(double radius, int segments, int rings, Rgb8 color) {
  ObjectModel object;
  object.id = "sphere";
  object.source = "generated:sphere";
  Mesh& mesh = object.mesh;
  mesh.base_color = color;
  const auto add = [&](const Eigen::Vector3d& unit) {
    mesh.positions.push_back((radius * unit).cast<float>());
    mesh.normals.push_back(unit.cast<float>());
  };
  add(Eigen::Vector3d::UnitZ());  // north pole, vertex 0
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      add({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  }
  add(-Eigen::Vector3d::UnitZ());  // south pole, last vertex
  const auto ring_vertex = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  const int south = static_cast<int>(mesh.positions.size()) - 1;
  // (theta, phi) increasing: e_theta x e_phi points outwards, so these are counter-clockwise.
  for (int j = 0; j < segments; ++j) {
    mesh.triangles.emplace_back(0, ring_vertex(1, j), ring_vertex(1, j + 1));
    mesh.triangles.emplace_back(south, ring_vertex(rings - 1, j + 1), ring_vertex(rings - 1, j));
  }
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      mesh.triangles.emplace_back(ring_vertex(i, j), ring_vertex(i + 1, j), ring_vertex(i, j + 1));
      mesh.triangles.emplace_back(ring_vertex(i + 1, j), ring_vertex(i + 1, j + 1),
                                  ring_vertex(i, j + 1));
    }
  }
  return object;
}

ObjectModel MakeCube(double side, Rgb8 color, bool with_normals) {
  ObjectModel object;
  object.id = "cube";
  object.source = "generated:cube";
  object.mesh.base_color = color;
  const float h = static_cast<float>(side / 2);
  const Eigen::Vector3f x = Eigen::Vector3f::UnitX(), y = Eigen::Vector3f::UnitY(),
                        z = Eigen::Vector3f::UnitZ();
  AddFace(h * x, y, z, h, with_normals, &object.mesh);
  AddFace(-h * x, z, y, h, with_normals, &object.mesh);
  AddFace(h * y, z, x, h, with_normals, &object.mesh);
  AddFace(-h * y, x, z, h, with_normals, &object.mesh);
  AddFace(h * z, x, y, h, with_normals, &object.mesh);
  AddFace(-h * z, y, x, h, with_normals, &object.mesh);
  return object;
}

ObjectModel MakeQuad(double side, Rgb8 color) {
  ObjectModel object;
  object.id = "quad";
  object.source = "generated:quad";
  object.mesh.base_color = color;
  const float h = static_cast<float>(side / 2);
  // y x x = -z: the face looks towards -z.
  AddFace(Eigen::Vector3f::Zero(), Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitX(), h, true,
          &object.mesh);
  for (const Eigen::Vector3f& p : object.mesh.positions) {
    object.mesh.uvs.emplace_back((p.x() / h + 1) / 2, (1 - p.y() / h) / 2);
  }
  return object;
}

ObjectModel MakeSpherePointCloud(double radius, int count, Rgb8 color, float splat_radius) {
  ObjectModel object;
  object.id = "sphere_points";
  object.source = "generated:sphere_points";
  Mesh& mesh = object.mesh;
  mesh.is_point_cloud = true;
  mesh.splat_radius = splat_radius;
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double rho = std::sqrt(1 - z * z), phi = i * golden_angle;
    const Eigen::Vector3d unit(rho * std::cos(phi), rho * std::sin(phi), z);
    mesh.positions.push_back((radius * unit).cast<float>());
    mesh.normals.push_back(unit.cast<float>());
    mesh.colors.push_back(color);
  }
  return object;
}

const ObjectModel& Banana() {
  static const Catalog* catalog =
      new Catalog(LoadCatalog(std::string(EVALRUN_SOURCE_DIR) + "/datasets/ycb.json", {"banana"}));
  return catalog->Find("banana");
}

}  // namespace evalrun::testing
