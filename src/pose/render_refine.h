#pragma once

// Render-and-compare refinement: the VCSH paper's verification score (render_compare.h) used
// as the objective of a search instead of only as a gate. ICP aligns geometry and cannot see
// what only colour tells apart: the turn of a round can about its axis (its label), a box
// against its half-turned self (front and back prints). So, after ICP:
//  1. hypotheses: the pose and its half turns about the model's three principal axes through
//     its centroid, each re-aligned by the caller's ICP; the pose and a half-turned one also
//     spun in `spins`
//     steps about every axis of near rotational symmetry of the shape (the other two principal
//     spreads within symmetry_tolerance of each other: a can's axis), where ICP is blind to
//     any turn; the best scoring hypothesis is kept;
//  2. a pattern search over small turns about those axes through the centroid, step halved
//     from start_step_deg to min_step_deg, keeping a turn only when it raises the score.
// The score function is the caller's (it renders); this file only searches.

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "config/check.h"
#include "geometry/pose.h"
#include "pose/pose_model.h"
#include "pose/render_compare.h"

namespace evalrun {

struct RenderRefineOptions {
  bool enabled = false;
  bool half_turns = true;
  int spins = 12;
  double symmetry_tolerance = 0.1;
  double start_step_deg = 8;
  double min_step_deg = 1;
  int max_renders = 100;

  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled,
      "after ICP, search the pose that maximises the render-and-compare score "
      "(verify.render_compare's tolerances and weight): finds what colour alone tells apart, "
      "e.g. a can's turn about its axis or a box's half turn (rendered test views only)");
    v("half_turns", half_turns,
      "also try the pose turned by 180 degrees about each principal axis of the model, "
      "re-refined by ICP");
    v("spins", spins,
      "turns (every 360/spins degrees; even) tried about each axis the shape is nearly "
      "symmetric about, from the pose and from one half-turned pose; 1: none");
    v("symmetry_tolerance", symmetry_tolerance,
      "a principal axis counts as a symmetry axis when the other two principal spreads differ "
      "by less than this fraction");
    v("start_step_deg", start_step_deg, "first turn step of the pattern search, degrees");
    v("min_step_deg", min_step_deg,
      "the search stops after this step, degrees (steps halve from start_step_deg)");
    v("max_renders", max_renders,
      "renders per trial at most (0.4-0.8 ms each here for 1-100k-triangle models)");
  }
  void Check() const {
    CheckRange("start_step_deg", start_step_deg, 0.01, 90);
    CheckRange("min_step_deg", min_step_deg, 0.01, start_step_deg);
    CheckRange("max_renders", max_renders, 1, 100000);
    CheckRange("spins", spins, 1, 360);
    // Even, so that a half turn is one of the spins (what the search relies on).
    if (spins != 1 && spins % 2 != 0)
      throw OptionError("spins", "expected 1 or an even number, found " + std::to_string(spins));
    CheckRange("symmetry_tolerance", symmetry_tolerance, 0, 1);
  }
};

// The model's centroid and principal axes (columns, unit, right-handed, largest spread first),
// model frame: the pivot and axes of the turns.
struct ModelAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d spreads = Eigen::Vector3d::Zero();  // variance along each axis, m^2
  double radius = 0;  // the farthest model point from the centroid, m
};
ModelAxes PrincipalAxes(const PoseModel& model);

// The principal axes (0..2) about which the shape is nearly rotationally symmetric: the other
// two spreads differ by at most `tolerance` of the larger.
std::vector<int> SymmetryAxes(const ModelAxes& model_axes, double tolerance);

// `cam_from_model` turned by `angle_rad` about model axis `axis` (unit, model frame) through
// the model point `pivot`: the pivot stays where it is in the camera.
Pose TurnAboutModelAxis(const Pose& cam_from_model, const Eigen::Vector3d& pivot,
                        const Eigen::Vector3d& axis, double angle_rad);

// Scores a pose (higher is better; NaN is worse than anything).
using PoseScorer = std::function<RenderComparison(const Pose& cam_from_model)>;
// ICP from a pose; returns the refined pose. Called once per half turn tried, axes in order
// 0, 1, 2 (so the caller can keep the winning half turn's own ICP statistics).
using PoseRealigner = std::function<Pose(const Pose& cam_from_model)>;

struct RenderRefineResult {
  Pose cam_from_model;
  RenderComparison comparison;  // of cam_from_model
  int renders = 0;
  int half_turn = -1;  // the principal axis whose half turn won, -1: none
};

// Steps 1 and 2 above from `start` (already refined). `realign` may be null (half turns are
// then scored as turned). Deterministic: no random draws.
RenderRefineResult RefineByRendering(const Pose& start, const ModelAxes& model_axes,
                                     const PoseScorer& score, const PoseRealigner& realign,
                                     const RenderRefineOptions& options);

}  // namespace evalrun
