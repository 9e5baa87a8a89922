#include "runner/scene_composer.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "geometry/angles.h"
#include "util/error.h"

namespace evalrun {
namespace {

void CheckInterval(const char* key, const std::vector<double>& range, double min, double max) {
  if (range.size() != 2 || range[0] > range[1] || range[0] < min || range[1] > max)
    throw OptionError(
        key, fmt::format("expected [min, max] with {} <= min <= max <= {}, found [{}]", min, max,
                         fmt::join(range, ", ")));
}

double Lerp(const std::vector<double>& range, double u) {
  return range[0] + u * (range[1] - range[0]);
}

Eigen::AlignedBox3d BoundsOf(const ObjectModel& object) {
  if (object.mesh.positions.empty())
    throw InputError(fmt::format("{}: cannot place an empty mesh in a test scene", object.id));
  return object.mesh.Bounds().cast<double>();
}

// The horizontal direction the camera looks along, in the target's model frame: the optical
// axis projected on the support plane; looking straight down, the image's down axis instead.
Eigen::Vector2d LineOfSight(const Pose& cam_from_target) {
  Eigen::Vector2d forward = cam_from_target.rotation.row(2).head<2>().transpose();
  if (forward.norm() < 1e-6) forward = cam_from_target.rotation.row(1).head<2>().transpose();
  return forward.normalized();
}

// An object's footprint on the support plane: its bounding rectangle, turned with it.
struct Footprint {
  Eigen::Vector2d centre;
  Eigen::Matrix2d axes;  // columns: the rectangle's unit axes
  Eigen::Vector2d half;
};

Footprint FootprintOf(const ObjectModel& object, const Pose& target_from_model) {
  const Eigen::AlignedBox3d box = BoundsOf(object);
  return {(target_from_model * box.center()).head<2>(),
          target_from_model.rotation.topLeftCorner<2, 2>(), box.sizes().head<2>() / 2};
}

// Separating-axis test of two rectangles each grown by half of `gap`.
bool Overlap(const Footprint& a, const Footprint& b, double gap) {
  const Eigen::Vector2d d = b.centre - a.centre;
  for (const Footprint* f : {&a, &b}) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d n = f->axes.col(k);
      double reach = gap;
      for (const Footprint* g : {&a, &b})
        for (int j = 0; j < 2; ++j) reach += g->half[j] * std::abs(g->axes.col(j).dot(n));
      if (std::abs(d.dot(n)) > reach) return false;
    }
  }
  return true;
}

}  // namespace

void TestSceneOptions::Check() const {
  // RenderScene draws at most 255 objects, the target included.
  CheckRange("distractors", distractors, 0, 254);
  CheckInterval("lateral_m", lateral_m, 0, 100);
  CheckInterval("depth_m", depth_m, -100, 100);
  CheckInterval("yaw_deg", yaw_deg, -720, 720);
  CheckRange("gap_m", gap_m, 0, 100);
  CheckRange("max_target_occlusion", max_target_occlusion, 0, 1);
  CheckRange("tries", tries, 1, 1000);
}

std::vector<DistractorDraw> DrawDistractors(const TestSceneOptions& options, size_t object_count,
                                            size_t target, Rng& rng) {
  std::vector<size_t> others;
  for (size_t i = 0; i < object_count; ++i)
    if (i != target) others.push_back(i);
  std::vector<DistractorDraw> draws;
  if (others.empty()) return draws;
  std::shuffle(others.begin(), others.end(), rng);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int i = 0; i < options.distractors; ++i) {
    DistractorDraw draw;
    draw.object = others[static_cast<size_t>(i) % others.size()];
    for (int k = 0; k < options.tries; ++k) {
      DistractorDraw::Candidate candidate;
      const double side = unit(rng) < 0.5 ? -1.0 : 1.0;
      candidate.lateral_m = side * Lerp(options.lateral_m, unit(rng));
      candidate.depth_m = Lerp(options.depth_m, unit(rng));
      candidate.yaw_rad = DegToRad(Lerp(options.yaw_deg, unit(rng)));
      draw.candidates.push_back(candidate);
    }
    draws.push_back(std::move(draw));
  }
  return draws;
}

Pose PlaceDistractor(const ObjectModel& target, const ObjectModel& distractor,
                     const Pose& cam_from_target, const DistractorDraw::Candidate& candidate) {
  const Eigen::AlignedBox3d target_box = BoundsOf(target), box = BoundsOf(distractor);
  const Eigen::Vector2d forward = LineOfSight(cam_from_target);
  const Eigen::Vector2d across(-forward.y(), forward.x());
  const Eigen::Vector2d centre =
      target_box.center().head<2>() + candidate.lateral_m * across + candidate.depth_m * forward;
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(candidate.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d turned_centre = turn * box.center();
  // A turn about z keeps the lowest z: the distractor rests on the target's support plane.
  return Pose(turn, Eigen::Vector3d(centre.x() - turned_centre.x(), centre.y() - turned_centre.y(),
                                    target_box.min().z() - box.min().z()));
}

ComposedScene ComposeTestView(Renderer& renderer, const std::vector<ObjectModel>& objects,
                              size_t target, const Pose& cam_from_target, const Lighting& lighting,
                              const TestSceneOptions& options, Rng& rng, RenderedView* view) {
  EVALRUN_CHECK(target < objects.size(), "the target is one of the objects");
  const ObjectModel& target_object = objects[target];
  ComposedScene scene;
  renderer.Render(target_object, cam_from_target, lighting, view);
  scene.target_pixels_alone = scene.target_pixels = view->CountMaskPixels();
  if (options.distractors == 0) return scene;

  const std::vector<DistractorDraw> draws = DrawDistractors(options, objects.size(), target, rng);
  std::vector<Footprint> footprints{FootprintOf(target_object, Pose())};
  std::vector<SceneObject> scene_objects{{&target_object, cam_from_target}};
  const double max_hidden =
      options.max_target_occlusion * static_cast<double>(scene.target_pixels_alone);
  // Candidates render here; an accepted one is swapped into `view`, so the final scene is
  // never rendered twice.
  RenderedView scratch;
  for (const DistractorDraw& draw : draws) {
    const ObjectModel& object = objects[draw.object];
    bool placed = false;
    for (const DistractorDraw::Candidate& candidate : draw.candidates) {
      const Pose target_from_model =
          PlaceDistractor(target_object, object, cam_from_target, candidate);
      const Footprint footprint = FootprintOf(object, target_from_model);
      if (std::any_of(footprints.begin(), footprints.end(), [&](const Footprint& other) {
            return Overlap(footprint, other, options.gap_m);
          })) {
        ++scene.redraws;
        continue;
      }
      scene_objects.push_back({&object, cam_from_target * target_from_model});
      renderer.RenderScene(scene_objects, 0, lighting, &scratch);
      const size_t visible = scratch.CountMaskPixels();
      const size_t hidden =
          scene.target_pixels_alone > visible ? scene.target_pixels_alone - visible : 0;
      if (static_cast<double>(hidden) > max_hidden) {
        scene_objects.pop_back();
        ++scene.redraws;
        continue;
      }
      std::swap(*view, scratch);
      scene.target_pixels = visible;
      footprints.push_back(footprint);
      scene.distractors.push_back({draw.object, target_from_model});
      placed = true;
      break;
    }
    if (!placed) ++scene.dropped;
  }
  return scene;
}

}  // namespace evalrun
