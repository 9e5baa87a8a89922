#pragma once

#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "dataset/mesh.h"
#include "geometry/pose.h"
#include "geometry/view_sampling.h"
#include "render/renderer.h"

namespace evalrun {

// Test views with a planar background: an object standing on a table top, seen from above,
// rendered with Renderer::RenderScene. The world frame is the table's: z up, the table top is
// the plane z = 0, and the object's lowest point rests on it above the world origin.

struct TableOptions {
  Eigen::Vector3d extent = Eigen::Vector3d(2.0, 2.0, 0.03);  // x, y size and thickness, metres
  Rgb8 color{150, 115, 80};

  template <class V>
  void VisitFields(V& v) {
    v("extent", extent, "table size along x and y, and its thickness, metres");
    v("color", color, "table colour");
  }
  void Check() const {
    for (int i = 0; i < 3; ++i) CheckPositive("extent", extent[i]);
  }
};

// A flat box whose top face is the z = 0 plane of its model frame, centred on the z axis.
// Make it once and keep it: renderers cache models by address.
ObjectModel MakeTable(const TableOptions& options);

struct TableScene {
  Pose cam_from_world;
  Pose world_from_model;             // the object on the table
  std::vector<SceneObject> objects;  // {object, table}: RenderScene with target 0
  // The table top in the camera frame, n . x + d = 0, with the camera on the positive side.
  Eigen::Vector3d table_normal = Eigen::Vector3d::UnitZ();
  double table_offset = 0;
};

// Puts `object`, turned by `world_from_model_rotation`, on `table` so that its lowest vertex
// touches z = 0 and its bounding-box centre is above the origin, and places the camera on the
// view sphere around that centre (`camera`: azimuth about world z, elevation above the table,
// which must be positive, distance, roll). Both models must outlive the returned poses' use.
TableScene PlaceOnTable(const ObjectModel& object, const ObjectModel& table,
                        const Eigen::Matrix3d& world_from_model_rotation, const ViewPoint& camera);

}  // namespace evalrun
