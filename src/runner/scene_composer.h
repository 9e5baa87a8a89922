#pragma once

#include <cstddef>
#include <vector>

#include "config/check.h"
#include "dataset/mesh.h"
#include "geometry/pose.h"
#include "render/renderer.h"
#include "util/random.h"

namespace evalrun {

// Multi-object test scenes: besides the target, other objects of the catalog stand beside and
// behind it in the same image (the CCH paper's test scenes hold several objects and others of
// similar colours, so an image search meets look-alikes, not only a backdrop). A distractor
// stands on the target's support plane (the target model's lowest z, z up) and is placed
// relative to the line of sight seen from above: `lateral_m` across it (either side at
// random), `depth_m` along it (positive: farther from the camera), both between the objects'
// bounding-box centres, turned about z by `yaw_deg`. A placement is drawn again (up to
// `tries` in all, then that distractor is dropped) when its footprint (its bounding rectangle,
// turned with it, grown by `gap_m`) overlaps another object's, or when the distractors placed
// so far with it hide more than `max_target_occlusion` of the target's pixels.
struct TestSceneOptions {
  int distractors = 0;
  std::vector<double> lateral_m{0.05, 0.25};
  std::vector<double> depth_m{-0.2, 0.3};
  std::vector<double> yaw_deg{0, 360};
  double gap_m = 0.01;
  double max_target_occlusion = 0.3;
  int tries = 8;

  template <class V>
  void VisitFields(V& v) {
    v("distractors", distractors,
      "other catalog objects rendered into every test image beside and behind the target "
      "(0: the target alone); each a different object while there are enough, placed by "
      "draws seeded per object and view (the same in every sweep condition)");
    v("lateral_m", lateral_m,
      "[min, max] offset of a distractor's centre across the line of sight from the "
      "target's, either side at random, metres");
    v("depth_m", depth_m,
      "[min, max] offset of a distractor's centre along the line of sight from the target's "
      "(positive: behind it), metres");
    v("yaw_deg", yaw_deg, "[min, max] turn of a distractor about the vertical, degrees");
    v("gap_m", gap_m,
      "least gap between the objects' footprints (bounding rectangles on the support plane), "
      "metres: placements closer are drawn again");
    v("max_target_occlusion", max_target_occlusion,
      "largest fraction of the target's pixels the distractors may hide: a placement hiding "
      "more is drawn again");
    v("tries", tries, "placements drawn per distractor before it is dropped");
  }
  void Check() const;
};

// A distractor's candidate placements, all drawn before any is tested so that the random
// stream does not depend on which are accepted (the same draws in every sweep condition).
struct DistractorDraw {
  struct Candidate {
    double lateral_m = 0;  // signed: the side is drawn too
    double depth_m = 0;
    double yaw_rad = 0;
  };
  size_t object = 0;  // index into the catalog's objects
  std::vector<Candidate> candidates;
};

// `options.distractors` draws of `options.tries` candidates each. The objects are the others
// of `object_count` in a random order, repeated when there are fewer than asked; none when the
// target is the only object.
std::vector<DistractorDraw> DrawDistractors(const TestSceneOptions& options, size_t object_count,
                                            size_t target, Rng& rng);

// The candidate's pose in the target's model frame, for a camera at `cam_from_target`.
Pose PlaceDistractor(const ObjectModel& target, const ObjectModel& distractor,
                     const Pose& cam_from_target, const DistractorDraw::Candidate& candidate);

struct PlacedDistractor {
  size_t object = 0;  // index into the catalog's objects
  Pose target_from_model;
};

struct ComposedScene {
  std::vector<PlacedDistractor> distractors;
  size_t target_pixels_alone = 0;  // the target rendered alone
  size_t target_pixels = 0;        // in the scene
  int redraws = 0;                 // candidates rejected
  int dropped = 0;                 // distractors without an acceptable candidate

  double TargetOcclusion() const {
    return target_pixels_alone == 0 ? 0.0
                                    : 1.0 - static_cast<double>(target_pixels) /
                                                static_cast<double>(target_pixels_alone);
  }
};

// Renders the test view of objects[target] seen from `cam_from_target` into `view`. Without
// distractors this is exactly Renderer::Render. With them, rgb and depth hold every object,
// and mask, cam_from_model and object_id are the target's (Renderer::RenderScene). Draws from
// `rng` only when distractors are asked for. `objects` must outlive the renderer (it caches
// models by address).
ComposedScene ComposeTestView(Renderer& renderer, const std::vector<ObjectModel>& objects,
                              size_t target, const Pose& cam_from_target, const Lighting& lighting,
                              const TestSceneOptions& options, Rng& rng, RenderedView* view);

}  // namespace evalrun
