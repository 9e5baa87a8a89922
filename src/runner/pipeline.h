#pragma once

// The seam every method plugs into. A pipeline is one row of the tables: it learns what it needs
// from the training views (through the TrainingStore, which caches and shares), and turns one
// prepared test case into a TrialOutcome: ranked object hypotheses, the first with a pose, and
// what each stage took. The runner plans, prepares test cases (test_source.h), runs every
// pipeline on each and scores every outcome the same way (outcome.h): pipelines never see the
// ground truth except where the config tells them the object (Scaling Series' known_object).
//
// Adding a pipeline: one file that implements Pipeline and a PipelineRegistration, and one line
// in pipeline_registry.cc (docs/architecture.md).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/document.h"
#include "config/fields.h"
#include "dataset/catalog.h"
#include "descriptors/descriptor.h"
#include "geometry/pose.h"
#include "metrics/score.h"
#include "pose/distance_field.h"
#include "pose/pose_model.h"
#include "pose/render_refine.h"
#include "render/renderer.h"
#include "runner/experiment.h"
#include "runner/results.h"

namespace evalrun {

class TrainingStore;  // runner/training_store.h

// What every trial shares, per catalog object, built once per run and read-only after.
struct ObjectModels {
  std::vector<PoseModel> pose;
  std::vector<MetricModel> metric;
  std::vector<ModelAxes> axes;  // of each PoseModel: render_refine's turns, depth_window's band
  // Scaling Series' distance fields, where a pipeline needs them (PipelineNeeds); else empty.
  std::vector<std::unique_ptr<const DistanceField>> fields;
};

// What a pipeline reads of a test case; the runner fails the row with a one-line reason when
// the test case lacks it.
struct PipelineNeeds {
  bool colour = false;  // point or pixel colours (a capture without colour has none)
  // Segments the image itself: in a scene it runs once on the whole image (the object's mask
  // as the truth), not on each cluster.
  bool whole_image = false;
  bool distance_fields = false;  // ObjectModels::fields
};

// Signatures computed for one test case, so rows that share a trained descriptor (one
// descriptor, several classifiers) describe it once; each row reports the time it took.
struct SignatureMemo {
  struct Entry {
    const void* owner;  // the trained descriptor
    Signature signature;
    double ms = 0;
    std::string error;  // the DescriptorError's message, when it failed
  };
  std::vector<Entry> entries;
};

// One test case as a pipeline sees it.
struct TrialInput {
  static constexpr size_t kNoObject = static_cast<size_t>(-1);
  const Observation* observation = nullptr;  // the points; the view where there is one
  // The true object's catalog index, kNoObject when unknown (a scene without ground truth).
  // Only pipelines the config tells the object (known_object) and the image search's Table I
  // scores may read it.
  size_t true_object = kNoObject;
  bool scene = false;            // a real capture: no rendered mask to score a search against
  uint64_t seed = 0;             // this test case's random draws
  Renderer* renderer = nullptr;  // the worker's, for render-and-compare; null: none
  SignatureMemo* signatures = nullptr;
};

// An object the pipeline proposes, best first. `score` is the matcher's distance (lower is
// better) or the classifier's score (higher is better); NaN where the pipeline has none.
struct Hypothesis {
  size_t object = 0;  // catalog index
  double score = TrialRow::kNaN;
};

// The image search's values (CCH, X-Y histograms; trials.csv columns, TrialRow's docs).
struct ImageSearchValues {
  double yaw_confidence = TrialRow::kNaN;
  int loc = -1;
  int winnr = 0;
  double winsz = TrialRow::kNaN, integrity = TrialRow::kNaN;
};

// What a pipeline found in one test case. A failed or rejected outcome keeps what it had found
// before it stopped (the row records it; only ok and refine_failed outcomes are scored).
struct TrialOutcome {
  TrialStatus status = TrialStatus::kOk;
  std::string message;
  std::vector<Hypothesis> hypotheses;      // the ranked objects (the first is the prediction)
  std::optional<Pose> cam_from_model;      // of hypotheses.front()
  double truth_distance = TrialRow::kNaN;  // metrics.truth_distance
  double inlier_fraction = TrialRow::kNaN;
  double render_score = TrialRow::kNaN;
  int icp_iterations = 0;
  double icp_rmse_mm = TrialRow::kNaN;
  ImageSearchValues image;
  double feature_ms = 0, match_ms = 0, pose_ms = 0;

  void Fail(std::string why) {
    status = TrialStatus::kFailed;
    message = std::move(why);
  }
};

// What a pipeline is built from: one descriptors[] entry under one sweep condition.
struct PipelineContext {
  const Experiment* condition = nullptr;  // the experiment with the condition applied
  size_t entry = 0;                       // index into condition->descriptors
  const Catalog* catalog = nullptr;
  const ObjectModels* models = nullptr;  // filled before the first Run
  int threads = 0;                       // for training

  const DescriptorEntry& descriptor_entry() const { return condition->descriptors[entry]; }
  const ExperimentOptions& options() const { return condition->options; }
};

class Pipeline {
 public:
  virtual ~Pipeline() = default;
  virtual PipelineNeeds needs() const = 0;
  // Announces the training databases it needs, before any of the condition's training: the
  // store trains all announced ones in one pass over the training views.
  virtual void RequestTraining(TrainingStore* store) const { (void)store; }
  // Takes or builds what it learned (trained, cached and shared through the store) and says
  // what that took, for summary.json.
  virtual TrainInfo Train(TrainingStore* store) = 0;
  // One test case; thread-safe (const, one pipeline for all workers) and deterministic.
  virtual TrialOutcome Run(const TrialInput& input) const = 0;
};

// A pipeline type of the registry.
struct PipelineRegistration {
  std::string name;  // "descriptor", "image_search", "scaling_series", ...
  // The descriptors[] "type" that selects it; empty for the descriptor-based pipelines, which
  // a descriptor type selects (SelectPipeline).
  std::string entry_type;
  // Reads and checks an entry's options (the spec without label, matcher and pose; `key` is
  // "descriptors[i]" for errors) and returns them resolved (defaults filled in): they key the
  // cache and go into manifest.json. Empty for the descriptor-based pipelines.
  std::function<nlohmann::json(const Document& document, const nlohmann::json& spec,
                               const std::string& key)>
      read_options;
  // The entry's documented options, keys under `prefix` (evalrun list options).
  std::function<std::vector<FieldDoc>(const std::string& prefix)> option_docs;
  // Needs rendered training and test images (LoadExperiment refuses test.sampler "surface").
  bool needs_images = false;
  std::function<std::unique_ptr<Pipeline>(const PipelineContext& context)> create;
};

// The registered pipelines, in registry order.
const std::vector<PipelineRegistration>& Pipelines();
// The registration named `name`; nullptr when there is none.
const PipelineRegistration* FindPipeline(const std::string& name);
// The registration whose entry_type is `type` (a pipeline without a descriptor); nullptr.
const PipelineRegistration* FindPipelineByEntryType(const std::string& type);
// The pipeline a descriptor runs in: "image_search" when it can search images, else
// "descriptor".
std::string SelectPipeline(const Descriptor& descriptor);

// Creates the pipeline of `context`'s entry (DescriptorEntry::pipeline).
std::unique_ptr<Pipeline> CreatePipeline(const PipelineContext& context);

}  // namespace evalrun
