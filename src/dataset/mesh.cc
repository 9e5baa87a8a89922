#include "dataset/mesh.h"

#include <cmath>

#include "dataset/mesh_ops.h"
#include "util/error.h"

namespace evalrun {

Eigen::AlignedBox3f Mesh::Bounds() const {
  Eigen::AlignedBox3f box;  // empty until extended
  for (const auto& p : positions) box.extend(p);
  return box;
}

std::vector<Eigen::Vector3f> AreaWeightedNormals(const std::vector<Eigen::Vector3f>& positions,
                                                 const std::vector<Eigen::Vector3i>& triangles) {
  std::vector<Eigen::Vector3d> sums(positions.size(), Eigen::Vector3d::Zero());
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = positions[t[0]].cast<double>();
    const Eigen::Vector3d b = positions[t[1]].cast<double>();
    const Eigen::Vector3d c = positions[t[2]].cast<double>();
    const Eigen::Vector3d twice_area_normal = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) sums[t[k]] += twice_area_normal;
  }
  std::vector<Eigen::Vector3f> normals(positions.size());
  for (size_t i = 0; i < sums.size(); ++i) {
    const double length = sums[i].norm();
    normals[i] =
        length > 0 ? Eigen::Vector3f((sums[i] / length).cast<float>()) : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

void ScaleMesh(float scale, Mesh* mesh) {
  for (auto& p : mesh->positions) p *= scale;
  // A point cloud's splat radius comes from its point spacing, in the file's units.
  if (mesh->is_point_cloud) mesh->splat_radius *= scale;
}

void TranslateMesh(const Eigen::Vector3f& offset, Mesh* mesh) {
  for (auto& p : mesh->positions) p += offset;
}

double SignedVolume(const Mesh& mesh) {
  double six_volume = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[t[2]].cast<double>();
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6;
}

void CheckMeshInvariants(const Mesh& mesh, const std::string& source) {
  const size_t n = mesh.positions.size();
  EVALRUN_CHECK(n > 0, source + ": no vertices");
  EVALRUN_CHECK(mesh.normals.empty() || mesh.normals.size() == n, source + ": normals size");
  EVALRUN_CHECK(mesh.uvs.empty() || mesh.uvs.size() == n, source + ": uvs size");
  EVALRUN_CHECK(mesh.colors.empty() || mesh.colors.size() == n, source + ": colors size");
  EVALRUN_CHECK(mesh.is_point_cloud || !mesh.triangles.empty(), source + ": no triangles");
  EVALRUN_CHECK(!mesh.texture || !mesh.uvs.empty(), source + ": texture without uvs");
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      EVALRUN_CHECK(t[k] >= 0 && static_cast<size_t>(t[k]) < n, source + ": index out of range");
  for (const auto& p : mesh.positions)
    EVALRUN_CHECK(p.allFinite(), source + ": non-finite position");
  for (const auto& normal : mesh.normals)
    EVALRUN_CHECK(std::abs(normal.norm() - 1) < 1e-3f, source + ": normal not unit length");
}

}  // namespace evalrun
