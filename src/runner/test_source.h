#pragma once

// Where test cases come from: rendered views of the catalog's objects (perturbed and
// preprocessed), whole-object surface samples (test.sampler "surface"), or real captures (the
// config's `scenes`). A source plans one sweep condition's test cases and prepares each for the
// pipelines: the observation(s), the ground truth, and the test case's own trials.csv columns.

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "descriptors/descriptor.h"
#include "geometry/pose.h"
#include "geometry/view_sampling.h"
#include "perturb/perturbation.h"
#include "preprocess/backproject.h"
#include "render/renderer.h"
#include "runner/experiment.h"
#include "runner/pipeline.h"
#include "runner/results.h"
#include "runner/scene_source.h"

namespace evalrun {

// One (condition, object, test view) of the plan; for a capture, `view` is the index of its file
// and `object` its ground truth (TrialInput::kNoObject without one).
struct TestCase {
  size_t condition = 0;
  size_t object = TrialInput::kNoObject;
  int view = 0;
  ViewPoint view_point;
};

// The ground truth a test case is scored against.
struct GroundTruth {
  size_t object = TrialInput::kNoObject;  // catalog index
  std::optional<Pose> cam_from_model;     // none: the recognition is scored alone
  // A capture that holds none of the dataset's objects (object "none"): `object` is kNoObject
  // and "not here" is the right answer.
  bool absent = false;
};

// An observation the pipelines run on, with its own columns (points, preprocessing time; a
// scene cluster's index).
struct PreparedView {
  Observation observation;
  TrialRow base;
};

// A test case made ready for the pipelines. Its views point into the worker's Workspace and
// stay valid until the worker prepares its next test case.
struct PreparedCase {
  // The test case's columns: trial, condition, object, view, render time, and what the
  // perturbations achieved (extras "achieved.<type>.<key>").
  TrialRow base;
  GroundTruth truth;
  bool has_colour = true;
  uint64_t seed = 0;  // of the pipelines' random draws in this test case
  // Rendered and surface views: one view. A capture: one per cluster; each pipeline's row is
  // chosen from its cluster rows (SelectSceneRow) and whole-image pipelines see `whole`.
  std::vector<PreparedView> views;
  bool scene = false;
  std::optional<PreparedView> whole;
  int truth_cluster = -1;
  std::string truth_id;  // a capture's ground-truth object id ("" without one)
  std::string failure;   // non-empty: the test case could not be prepared (every row fails)
  Lighting lighting;     // the view's light, after the perturbations (view.json)
};

// The test case's image: the view its pipelines saw (for a capture, the whole image with the
// object's cluster as mask); null for whole-object observations.
const RenderedView* TestView(const PreparedCase& prepared);

// Writes TestView as rgb/depth/mask/cloud/view.json into `folder` (output.write_views, `evalrun
// show`: the same bytes). False, writing nothing, when there is no image.
bool WriteTestView(const PreparedCase& prepared, const std::string& folder);

// Where output.write_views puts a test case's files, relative to the views folder.
std::string TestViewFolder(const TestCase& test, const std::string& object_id);

// A worker thread's buffers, reused from one test case to the next.
struct Workspace {
  std::unique_ptr<Renderer> renderer;  // created on the first rendered view
  RenderedView clean, perturbed;
  Cloud cloud;
  LoadedScene scene;
  std::vector<RenderedView> clusters;  // a capture's clusters, each the image with its mask
  RenderedView cluster;                // a capture's whole image with the object's mask
};

class TestSource {
 public:
  virtual ~TestSource() = default;
  // The condition's test cases in plan order. Throws InputError on bad input (a capture's
  // object that the dataset does not have).
  virtual std::vector<TestCase> Plan(size_t condition, const Catalog& catalog) const = 0;
  // Renders or loads, perturbs and preprocesses one test case. A capture that cannot be read
  // is a PreparedCase with `failure` set, not an exception.
  virtual PreparedCase Prepare(const TestCase& test, int64_t trial, const Catalog& catalog,
                               const ObjectModels& models, Workspace* workspace) const = 0;
};

// The source of one condition (`condition`: `base` with the sweep values applied), chosen from
// its options: `scenes.files`, else test.sampler "surface", else rendered views. The renderer
// and the perturbations' seeds are the base experiment's. Both must outlive the source.
std::unique_ptr<TestSource> CreateTestSource(const Experiment& base, const Experiment& condition,
                                             const std::vector<nlohmann::json>& condition_values);

}  // namespace evalrun
