#pragma once

// Rendered views of the VOSCH primitives (datasets/primitives49.json) for the perturbation
// tests and benchmark, plus small measurement helpers.

#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "geometry/pose.h"
#include "render/renderer.h"

namespace evalrun::testing {

// The primitives catalog, loaded once per process.
const Catalog& Primitives();

// Renders `object_id` with `cam_from_model` and `lighting` (one renderer per thread, default
// Kinect intrinsics 640x480).
RenderedView RenderPrimitive(const std::string& object_id, const Pose& cam_from_model,
                             const Lighting& lighting = {});

// A camera looking straight at the front face of a plane_* primitive (a 12 x 12 x 0.5 cm box)
// so that the face is at depth `face_depth` metres, centred in the image.
Pose FacingPlane(double face_depth);

// A view in which every pixel with depth > 0 or mask > 0 lies in the rectangle.
bool RectangleHoldsCoverage(const RenderedView& view);

// Equal buffers, intrinsics and rectangle.
bool SameView(const RenderedView& a, const RenderedView& b);

// HSV hue in degrees, in (-180, 180] (red at 0).
double HueDegrees(int r, int g, int b);

}  // namespace evalrun::testing
