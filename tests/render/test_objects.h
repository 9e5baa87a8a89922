#pragma once

// Meshes for the render, preprocess and benchmark tests: primitives built directly as
// ObjectModel values with exactly the properties the tests rely on, and the YCB banana.

#include <string>

#include <Eigen/Core>

#include "dataset/mesh.h"

namespace evalrun::testing {

// A UV sphere centred at the model origin with unit normals: `segments` around the z axis,
// `rings` from pole to pole.
ObjectModel MakeSphere(double radius, int segments, int rings, Rgb8 color);

// An axis-aligned cube of the given side centred at the origin, 4 vertices per face so each
// face has its own normal (or no normals at all, to exercise the faceted shading path).
ObjectModel MakeCube(double side, Rgb8 color, bool with_normals = true);

// A square of the given side in the model's z = 0 plane, centred at the origin, facing -z
// (towards a camera with cam_from_model rotation identity), uv (0,0) at its (-x, +y) corner,
// which such a camera sees bottom-left, and (1,1) at its (+x, -y) corner.
ObjectModel MakeQuad(double side, Rgb8 color);

// The vertices of a sphere of `radius` as a point cloud (golden-angle spiral) with normals.
ObjectModel MakeSpherePointCloud(double radius, int count, Rgb8 color, float splat_radius);

// The YCB banana (15.7k triangles, 4096^2 texture) from datasets/ycb.json via the dataset
// loader, loaded once per process and kept alive for the renderers that cache it by address.
const ObjectModel& Banana();

}  // namespace evalrun::testing
