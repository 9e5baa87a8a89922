#pragma once

// Model file loaders. Each returns the model in the file's own units and frame and feeds every
// byte it read (model, materials, textures) into `content`, so content hashes change exactly
// when a file that shapes the model changes. Broken files throw a one-line InputError naming
// the file (and the line, for text formats).

#include <string>

#include "dataset/mesh.h"
#include "dataset/texture.h"
#include "util/hash.h"

namespace evalrun {

// Wavefront OBJ: v (optionally with r g b in 0..1), vt, vn; faces v, v/vt, v//vn, v/vt/vn with
// negative (relative) indices, polygons fan-triangulated; mtllib/usemtl with Kd and map_Kd.
// Vertices are shared per unique v/vt/vn triple; missing normals are area-weighted averages of
// the faces around each position. A textured mesh takes its colour from the texture alone
// (base_color white); untextured materials give base_color, or vertex colours when they differ.
Mesh LoadObj(const std::string& path, TextureCache* textures, Hasher* content);

// PLY, ASCII or binary little/big endian: vertex x y z [nx ny nz] [red green blue [alpha]]
// (8-bit or 0..1 float colours), face vertex_indices (or vertex_index) lists, fan-triangulated.
Mesh LoadPly(const std::string& path, Hasher* content);

// PCD point cloud (any PCL encoding, binary_compressed too) with x y z and optionally rgb/rgba
// and normal_x/y/z. Points with a non-finite coordinate are dropped (they mark missing depth).
// Missing normals are estimated by PCA over the 16 nearest neighbours, turned towards the
// recorded sensor origin when it lies outside the cloud, else away from the centroid. The splat
// radius is 0.75 x the median distance to the 4th nearest neighbour, which closes the gaps of a
// regular scan grid.
Mesh LoadPcd(const std::string& path, Hasher* content);

// Dispatches on the extension (.obj, .ply, .pcd, any case).
Mesh LoadModelFile(const std::string& path, TextureCache* textures, Hasher* content);

}  // namespace evalrun
