#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"

namespace evalrun {

// Area-weighted vertex normals: each triangle adds its (unnormalised) cross product to its
// corners, so large faces dominate small slivers. Vertices in no non-degenerate triangle get +z.
std::vector<Eigen::Vector3f> AreaWeightedNormals(const std::vector<Eigen::Vector3f>& positions,
                                                 const std::vector<Eigen::Vector3i>& triangles);

void ScaleMesh(float scale, Mesh* mesh);
void TranslateMesh(const Eigen::Vector3f& offset, Mesh* mesh);

// Volume enclosed by a closed triangle mesh: positive when triangles wind counter-clockwise
// seen from outside (the winding back-face culling relies on).
double SignedVolume(const Mesh& mesh);

// Internal consistency of a finished mesh (array sizes, index range, finite values, unit
// normals); a failure is a bug in a loader or generator, so it throws std::logic_error.
void CheckMeshInvariants(const Mesh& mesh, const std::string& source);

}  // namespace evalrun
