#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/symmetry.h"

namespace evalrun {

using Rgb8 = std::array<uint8_t, 3>;

// An 8-bit RGB image used as a diffuse texture. Row 0 is the top row of the image file.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3
};

// A renderable model in metres, in its own model frame. Either a triangle mesh or, with
// is_point_cloud, a coloured point set drawn as depth-tested splats.
// Per-vertex arrays are either empty or the size of `positions`.
struct Mesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;    // unit length
  std::vector<Eigen::Vector2f> uvs;        // OBJ convention: (0,0) is the bottom-left of the image
  std::vector<Rgb8> colors;                // vertex colours
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  std::shared_ptr<const Texture> texture;  // modulates the diffuse colour when uvs are present
  Rgb8 base_color{200, 200, 200};          // diffuse colour where neither colours nor texture
  bool is_point_cloud = false;
  float splat_radius = 0.0015f;  // metres, for point clouds

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  Eigen::AlignedBox3f Bounds() const;
};

// One object of a catalog: its id, the mesh the renderer draws, and what the metrics need.
struct ObjectModel {
  std::string id;
  std::string source;  // the file path, or "generated:<shape>" for primitives
  Mesh mesh;
  Symmetry symmetry;
  // Hash of everything that made the mesh (file contents, scale, colour, generator
  // parameters): training caches key on it.
  uint64_t content_hash = 0;
  int bop_obj_id = 0;  // the manifest's bop_obj_id; 0: none (BOP exports use the 1-based place)
};

}  // namespace evalrun
