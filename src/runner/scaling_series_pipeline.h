#pragma once

// The "scaling_series" pipeline row (Schwarz/Stückler et al., textureless objects for
// autonomous exploration, sections 2.1 and 3): no descriptor. Each object class has a colour
// model learned from its training images; a test image is segmented by it, the depth points
// under each large foreground component are one candidate, the Scaling Series searches the
// class model's pose from the candidate's centroid with unknown orientation, ICP refines the
// best particle, and validation thresholds the inlier fraction (which rejects same-coloured
// clutter). With known_object (the paper's setting: a detector per class) only the test
// object's class is searched; otherwise every class is, and the best validated one is the
// prediction.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/fields.h"
#include "dataset/catalog.h"
#include "geometry/pose.h"
#include "pose/distance_field.h"
#include "pose/pose_model.h"
#include "pose/refine.h"
#include "pose/scaling_series.h"
#include "pose/verify.h"
#include "preprocess/colour_segmentation.h"
#include "render/renderer.h"
#include "runner/results.h"

namespace evalrun {

struct ExperimentOptions;

// The descriptors[] type that selects this pipeline.
inline constexpr const char* kScalingSeriesType = "scaling_series";

// A descriptors[] entry {"type": "scaling_series", ...}. The search itself is configured in
// pose.scaling_series (shared with pose.initial "scaling_series").
struct ScalingSeriesPipelineOptions {
  bool known_object = true;
  int training_views = 60;
  int candidates = 3;
  int min_points = 30;
  double min_depth_support = 0.8;
  double depth_tolerance_mm = 20;
  double min_colour_coverage = 0.25;
  ColourSegmentationOptions segmentation;
  RefineOptions refine = DefaultRefine();
  VerifyOptions validation = DefaultValidation();

  template <class V>
  void VisitFields(V& v) {
    v("known_object", known_object,
      "search only the test object's class (the paper: one detector per class); false: "
      "every class, the best validated one is the prediction");
    v("training_views", training_views,
      "training images per object for its colour model (evenly strided over train views)");
    v("candidates", candidates,
      "largest foreground components tried per class (same-coloured clutter makes several)");
    v("min_points", min_points, "candidates with fewer depth points are skipped");
    v("min_depth_support", min_depth_support,
      "validation also requires this share of the posed model's camera-facing surface to be "
      "seen in the depth image (not floating in free space); 0: the paper's inlier test alone");
    v("depth_tolerance_mm", depth_tolerance_mm,
      "a model point is seen when the pixel's depth is within this of its own, millimetres");
    v("min_colour_coverage", min_colour_coverage,
      "validation also requires this share of the posed model's seen surface (the depth-"
      "supported points) to lie in the class's colour foreground: a model fitted to a small "
      "same-coloured patch of another surface (a can on a carton's blue label) is seen as that "
      "surface, not as the object; 0: off");
    v("segmentation", segmentation, "colour model and foreground segmentation (section 2.1)");
    v("refine", refine, "ICP from the best particle (section 3.3)");
    v("validation", validation,
      "validation by the inlier fraction of the candidate's points (section 3.3); a pose "
      "under min_inlier_fraction is rejected");
  }
  void Check() const;

  // ICP starts from a particle annealed to a 3 cm surface width, so it needs a wider
  // correspondence gate than refinement after a view match.
  static RefineOptions DefaultRefine();
  static VerifyOptions DefaultValidation();
};

// What the row learned: one colour model per catalog object (foreground: its training pixels;
// background: every other object's).
struct ScalingSeriesModels {
  std::vector<ColourModel> colour;
  TrainInfo info;
};

// Renders `options.training_views` training views per object and builds the colour models.
ScalingSeriesModels TrainScalingSeriesModels(const ExperimentOptions& experiment,
                                             const Catalog& catalog,
                                             const ScalingSeriesPipelineOptions& options,
                                             int threads);

// Per object, the distance fields the search needs (built once, shared read-only). Throws
// InputError naming `config_path` and pose.scaling_series.field_cell_mm when a grid would
// exceed kMaxFieldNodes nodes.
inline constexpr double kMaxFieldNodes = 2e8;
std::vector<std::unique_ptr<const DistanceField>> BuildDistanceFields(
    const std::vector<PoseModel>& models, const ScalingSeriesOptions& options, int threads,
    const std::string& config_path);

struct ScalingSeriesOutcome {
  std::vector<size_t> ranked;  // catalog indices, best first (empty: nothing found)
  std::optional<Pose> cam_from_model;
  double inlier_fraction = TrialRow::kNaN;
  double depth_support = TrialRow::kNaN;    // DepthConsistency's fraction
  double colour_coverage = TrialRow::kNaN;  // DepthSupport::region_coverage
  bool accepted = false;
  int icp_iterations = 0;
  size_t points = 0;  // depth points of the chosen candidate
  double segment_ms = 0, pose_ms = 0;
  std::string message;  // why nothing was accepted
};

// One test view through the row. `true_object` is the test object's catalog index (used only
// with known_object; TrialInput::kNoObject: every class is searched). Deterministic for a seed.
ScalingSeriesOutcome RunScalingSeriesPipeline(
    const ScalingSeriesPipelineOptions& options, const ScalingSeriesOptions& search,
    const ScalingSeriesModels& models, const std::vector<PoseModel>& pose_models,
    const std::vector<std::unique_ptr<const DistanceField>>& fields, const RenderedView& view,
    size_t true_object, uint64_t seed);

struct PipelineRegistration;  // runner/pipeline.h
// The registry entry of the pipeline (pipeline_registry.cc).
PipelineRegistration ScalingSeriesPipelineRegistration();

}  // namespace evalrun
