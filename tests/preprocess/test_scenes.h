#pragma once

// Rendered views for the preprocess tests and benchmark: objects alone and standing on a table.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "dataset/mesh.h"
#include "geometry/view_sampling.h"
#include "preprocess/backproject.h"
#include "preprocess/table_scene.h"
#include "render/renderer.h"

namespace evalrun::testing {

// One rendered table view: the scene, its view (mask = the object's visible pixels), the
// per-pixel instance ids (1 object, 2 table) and the back-projected cloud.
struct TableView {
  TableScene scene;
  RenderedView view;
  std::vector<uint8_t> ids;
  Cloud cloud;
};

void RenderTableView(Renderer& renderer, const ObjectModel& object, const ObjectModel& table,
                     const Eigen::Matrix3d& world_from_model_rotation, const ViewPoint& camera,
                     TableView* out);

// Primitives from src/dataset/primitives.h as catalog objects, with a colour.
ObjectModel PrimitiveObject(const char* id, Mesh mesh, Rgb8 color);

// Angle between two directions in degrees.
double AngleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b);

double Median(std::vector<double> values);
double Percentile(std::vector<double> values, double fraction);

}  // namespace evalrun::testing
