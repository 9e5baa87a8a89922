#include "perturb/test_views.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "util/error.h"

namespace evalrun::testing {

const Catalog& Primitives() {
  static const Catalog* catalog = new Catalog(LoadCatalog(
      std::string(EVALRUN_SOURCE_DIR) + "/datasets/primitives49.json",
      {"plane_white", "plane_red", "plane_green", "sphere_white", "cube_red", "torus_green"}));
  return *catalog;
}

RenderedView RenderPrimitive(const std::string& object_id, const Pose& cam_from_model,
                             const Lighting& lighting) {
  thread_local std::unique_ptr<Renderer> renderer = CreateOsmesaRenderer(Intrinsics{});
  RenderedView view;
  renderer->Render(Primitives().Find(object_id), cam_from_model, lighting, &view);
  return view;
}

Pose FacingPlane(double face_depth) {
  // Half a turn about x: the model's +z (the face normal) points back at the camera.
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  return Pose(r, Eigen::Vector3d(0, 0, face_depth + 0.0025));
}

bool RectangleHoldsCoverage(const RenderedView& view) {
  for (int y = 0; y < view.height(); ++y) {
    for (int x = 0; x < view.width(); ++x) {
      const size_t i = static_cast<size_t>(y) * view.width() + x;
      if (view.depth[i] <= 0.0f && view.mask[i] == 0) continue;
      if (x < view.x_begin || x >= view.x_end || y < view.y_begin || y >= view.y_end) return false;
    }
  }
  return true;
}

bool SameView(const RenderedView& a, const RenderedView& b) {
  return a.intrinsics == b.intrinsics && a.rgb == b.rgb && a.depth == b.depth && a.mask == b.mask &&
         a.x_begin == b.x_begin && a.x_end == b.x_end && a.y_begin == b.y_begin &&
         a.y_end == b.y_end;
}

double HueDegrees(int r, int g, int b) {
  const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
  if (hi == lo) return 0.0;
  const double c = hi - lo;
  double h;
  if (hi == r) {
    h = 60.0 * (g - b) / c;
  } else if (hi == g) {
    h = 60.0 * ((b - r) / c + 2);
  } else {
    h = 60.0 * ((r - g) / c + 4);
  }
  while (h > 180) h -= 360;
  while (h <= -180) h += 360;
  return h;
}

}  // namespace evalrun::testing
