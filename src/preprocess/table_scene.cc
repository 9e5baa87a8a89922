#include "preprocess/table_scene.h"

#include <limits>

#include <fmt/format.h>

#include "dataset/primitives.h"
#include "util/error.h"
#include "util/hash.h"

namespace evalrun {

ObjectModel MakeTable(const TableOptions& options) {
  options.Check();
  ObjectModel table;
  table.id = "table";
  table.source = "generated:table";
  table.mesh = MakeBox(options.extent);
  const float half_thickness = static_cast<float>(options.extent.z() / 2);
  for (Eigen::Vector3f& p : table.mesh.positions) p.z() -= half_thickness;
  table.mesh.base_color = options.color;
  Hasher hasher;
  hasher.Add("table").Add(options.extent.x()).Add(options.extent.y()).Add(options.extent.z());
  for (uint8_t c : options.color) hasher.Add(static_cast<uint64_t>(c));
  table.content_hash = hasher.Digest();
  return table;
}

TableScene PlaceOnTable(const ObjectModel& object, const ObjectModel& table,
                        const Eigen::Matrix3d& world_from_model_rotation, const ViewPoint& camera) {
  if (object.mesh.positions.empty()) {
    throw InputError(fmt::format("{}: cannot place an empty mesh on a table", object.id));
  }
  if (!(camera.elevation > 0)) {
    throw InputError(
        fmt::format("table scene: expected a camera above the table (elevation > 0), found {} rad",
                    camera.elevation));
  }
  // The rotated model's bounding box in world axes.
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : object.mesh.positions) {
    box.extend(world_from_model_rotation * p.cast<double>());
  }
  const Eigen::Vector3d centre = box.center();
  const Eigen::Vector3d translation(-centre.x(), -centre.y(), -box.min().z());
  TableScene scene;
  scene.world_from_model = Pose(world_from_model_rotation, translation);
  // The camera looks at the object's bounding-box centre, now above the origin.
  const Eigen::Vector3d target(0, 0, centre.z() - box.min().z());
  scene.cam_from_world = CamFromModelForView(camera) * Pose(Eigen::Matrix3d::Identity(), -target);
  scene.objects = {{&object, scene.cam_from_world * scene.world_from_model},
                   {&table, scene.cam_from_world}};
  scene.table_normal = scene.cam_from_world.rotation * Eigen::Vector3d::UnitZ();
  scene.table_offset = -scene.table_normal.dot(scene.cam_from_world.translation);
  if (scene.table_offset < 0) {
    scene.table_normal = -scene.table_normal;
    scene.table_offset = -scene.table_offset;
  }
  return scene;
}

}  // namespace evalrun
