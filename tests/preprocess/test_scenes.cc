#include "preprocess/test_scenes.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace evalrun::testing {

void RenderTableView(Renderer& renderer, const ObjectModel& object, const ObjectModel& table,
                     const Eigen::Matrix3d& world_from_model_rotation, const ViewPoint& camera,
                     TableView* out) {
  out->scene = PlaceOnTable(object, table, world_from_model_rotation, camera);
  renderer.RenderScene(out->scene.objects, 0, Lighting{}, &out->view, &out->ids);
  BackProject(out->view, &out->cloud);
}

ObjectModel PrimitiveObject(const char* id, Mesh mesh, Rgb8 color) {
  ObjectModel object;
  object.id = id;
  object.source = std::string("generated:") + id;
  object.mesh = std::move(mesh);
  object.mesh.base_color = color;
  return object;
}

double AngleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

double Median(std::vector<double> values) { return Percentile(std::move(values), 0.5); }

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0;
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(fraction * values.size()));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

}  // namespace evalrun::testing
