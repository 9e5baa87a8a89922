#include "runner/scaling_series_pipeline.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include <fmt/format.h>

#include "config/check.h"
#include "pose/multi_start.h"
#include "runner/experiment.h"
#include "runner/pipeline.h"
#include "runner/training_store.h"
#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {

RefineOptions ScalingSeriesPipelineOptions::DefaultRefine() {
  RefineOptions refine;
  refine.max_correspondence_mm = 40;
  refine.max_iterations = 60;
  return refine;
}

VerifyOptions ScalingSeriesPipelineOptions::DefaultValidation() {
  VerifyOptions validation;
  validation.inlier_distance_mm = 10;
  validation.min_inlier_fraction = 0.8;
  return validation;
}

void ScalingSeriesPipelineOptions::Check() const {
  CheckRange("training_views", training_views, 1, 1e6);
  CheckRange("candidates", candidates, 1, 1000);
  CheckRange("min_points", min_points, 3, 1e8);
  CheckRange("min_depth_support", min_depth_support, 0, 1);
  CheckPositive("depth_tolerance_mm", depth_tolerance_mm);
  CheckRange("min_colour_coverage", min_colour_coverage, 0, 1);
  segmentation.Check();
  refine.Check();
  validation.Check();
}

ScalingSeriesModels TrainScalingSeriesModels(const ExperimentOptions& experiment,
                                             const Catalog& catalog,
                                             const ScalingSeriesPipelineOptions& options,
                                             int threads) {
  // LoadExperiment refuses the sampler surface for this pipeline, naming the config.
  EVALRUN_CHECK(experiment.train.sampler != ViewSetOptions::Sampler::kSurface,
                "scaling_series colour models need rendered training views");
  Timer timer;
  struct Job {
    size_t object;
    ViewPoint view_point;
  };
  std::vector<Job> jobs;
  for (size_t o = 0; o < catalog.objects.size(); ++o) {
    Rng rng = MakeRng(experiment.seed, {"views", "train", catalog.objects[o].id});
    const std::vector<ViewPoint> views = experiment.train.Generate(rng);
    const size_t wanted = std::min(views.size(), static_cast<size_t>(options.training_views));
    for (size_t k = 0; k < wanted; ++k) jobs.push_back({o, views[k * views.size() / wanted]});
  }
  // Per-object foreground histograms; the background of object o is every other object's
  // foreground, so each view's pixels are counted once and spread afterwards.
  const size_t objects = catalog.objects.size();
  std::vector<ColourModel> own(objects, ColourModel(options.segmentation));
  std::vector<std::mutex> locks(objects);
  std::atomic<size_t> next{0};
  ParallelFor(static_cast<size_t>(ResolveThreadCount(threads)), threads, [&](size_t, int) {
    std::unique_ptr<Renderer> renderer;
    RenderedView view;
    for (size_t n = next.fetch_add(1); n < jobs.size(); n = next.fetch_add(1)) {
      if (renderer == nullptr)
        renderer = CreateOsmesaRenderer(experiment.camera, experiment.render);
      const ObjectModel& object = catalog.objects[jobs[n].object];
      renderer->Render(object, CamFromModelForView(jobs[n].view_point), experiment.lighting, &view);
      std::lock_guard<std::mutex> lock(locks[jobs[n].object]);
      for (int y = view.y_begin; y < view.y_end; ++y)
        for (int x = view.x_begin; x < view.x_end; ++x) {
          const size_t i = static_cast<size_t>(y) * view.width() + x;
          if (view.mask[i] != 0)
            own[jobs[n].object].AddForeground(
                {view.rgb[3 * i], view.rgb[3 * i + 1], view.rgb[3 * i + 2]});
        }
    }
  });
  ScalingSeriesModels models;
  models.colour.assign(objects, ColourModel(options.segmentation));
  for (size_t o = 0; o < objects; ++o) models.colour[o].Merge(own[o], /*as_foreground=*/true);
  for (size_t o = 0; o < objects; ++o)
    for (size_t other = 0; other < objects; ++other)
      if (other != o) models.colour[o].Merge(own[other], /*as_foreground=*/false);
  models.info.views = jobs.size();
  models.info.seconds = timer.ElapsedSeconds();
  Log(LogLevel::kInfo,
      "scaling_series: colour models of {} objects from {} training images in {:.2f} s", objects,
      jobs.size(), models.info.seconds);
  return models;
}

std::vector<std::unique_ptr<const DistanceField>> BuildDistanceFields(
    const std::vector<PoseModel>& models, const ScalingSeriesOptions& options, int threads,
    const std::string& config_path) {
  std::vector<std::unique_ptr<const DistanceField>> fields;
  for (const PoseModel& model : models) {
    // The grid reaches past the model by the first surface width, so every distance the first
    // iteration compares with epsilon is a grid value (beyond it, an upper estimate).
    Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
    if (!model.empty()) {
      lo = hi = model.points().front();
      for (const Eigen::Vector3f& p : model.points()) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    const double auto_initial = 0.5 * static_cast<double>((hi - lo).maxCoeff());
    const double initial =
        options.initial_epsilon_mm > 0 ? options.initial_epsilon_mm * 1e-3 : auto_initial;
    const double margin = std::max({initial, options.final_epsilon_mm * 1e-3, 0.02});
    const double cell = options.field_cell_mm * 1e-3;
    double nodes = 1;
    for (int a = 0; a < 3; ++a) nodes *= std::ceil((hi[a] - lo[a] + 2 * margin) / cell) + 1;
    if (nodes > kMaxFieldNodes)
      throw InputError(fmt::format(
          "{}: pose.scaling_series.field_cell_mm: expected a distance grid of at most {:.0f} "
          "nodes, found {:.3g} for {} ({} mm cells, {:.0f} mm margin from the initial epsilon)",
          config_path, kMaxFieldNodes, nodes, model.id(), options.field_cell_mm, margin * 1000));
    fields.push_back(std::make_unique<const DistanceField>(model, options.field_cell_mm * 1e-3,
                                                           margin, threads));
  }
  return fields;
}

namespace {

struct Candidate {
  PointSet points;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
};

// The depth points under each of the `count` largest components, camera frame.
std::vector<Candidate> Candidates(const ColourSegmentation& segmentation, const RenderedView& view,
                                  int count, int min_points) {
  const int components = std::min(count, static_cast<int>(segmentation.component_pixels.size()));
  std::vector<Candidate> candidates(static_cast<size_t>(components));
  const Intrinsics& k = view.intrinsics;
  for (int y = 0; y < view.height(); ++y)
    for (int x = 0; x < view.width(); ++x) {
      const size_t i = static_cast<size_t>(y) * view.width() + x;
      const int32_t label = segmentation.labels[i];
      const float z = view.depth[i];
      if (label == 0 || label > components || !(z > 0)) continue;
      const Eigen::Vector3f p(static_cast<float>((x - k.cx) / k.fx) * z,
                              static_cast<float>((y - k.cy) / k.fy) * z, z);
      candidates[static_cast<size_t>(label - 1)].points.xyz.push_back(p);
    }
  std::vector<Candidate> kept;
  for (Candidate& c : candidates) {
    if (c.points.size() < static_cast<size_t>(min_points)) continue;
    for (const Eigen::Vector3f& p : c.points.xyz) c.centroid += p;
    c.centroid /= static_cast<float>(c.points.size());
    kept.push_back(std::move(c));
  }
  return kept;
}

struct ClassResult {
  size_t object = 0;
  bool found = false;  // some candidate had enough points
  Pose cam_from_model;
  Verification verification;
  DepthSupport support;
  bool accepted = false;
  double score = -1;  // inlier fraction x depth support: what ranks candidates and classes
  int icp_iterations = 0;
  size_t points = 0;
};

}  // namespace

ScalingSeriesOutcome RunScalingSeriesPipeline(
    const ScalingSeriesPipelineOptions& options, const ScalingSeriesOptions& search,
    const ScalingSeriesModels& models, const std::vector<PoseModel>& pose_models,
    const std::vector<std::unique_ptr<const DistanceField>>& fields, const RenderedView& view,
    size_t true_object, uint64_t seed) {
  ScalingSeriesOutcome outcome;
  std::vector<size_t> classes;
  // Told no object (a scene without ground truth, or without the dataset's objects), it
  // searches every class.
  const bool known = options.known_object && true_object < models.colour.size();
  if (known)
    classes.push_back(true_object);
  else
    for (size_t o = 0; o < models.colour.size(); ++o) classes.push_back(o);

  std::vector<uint8_t> valid(view.depth.size());
  for (size_t i = 0; i < valid.size(); ++i) valid[i] = view.depth[i] > 0 ? 1 : 0;
  std::vector<ClassResult> results;
  for (size_t object : classes) {
    Timer timer;
    const ColourSegmentation segmentation =
        SegmentByColour(view.rgb, view.width(), view.height(), models.colour[object], valid);
    const std::vector<Candidate> candidates =
        Candidates(segmentation, view, options.candidates, options.min_points);
    outcome.segment_ms += timer.ElapsedMs();
    timer.Restart();
    ClassResult best;
    best.object = object;
    for (size_t c = 0; c < candidates.size(); ++c) {
      const Candidate& candidate = candidates[c];
      const ScalingSeriesResult series =
          EstimateScalingSeries(candidate.points.xyz, candidate.centroid, *fields[object], search,
                                DeriveSeed(seed, {pose_models[object].id(), std::to_string(c)}));
      // ICP from each mode of the series; the one the model fits best stands for the candidate.
      // The fit is measured even with validation off: it ranks modes, candidates and classes.
      VerifyOptions fit_options = options.validation;
      fit_options.enabled = true;
      const BestRefinement fitted = RefineBestOf(candidate.points, pose_models[object],
                                                 series.modes, options.refine, fit_options);
      const RefineResult& refined = fitted.refined;
      const Verification& verification = fitted.verification;
      const DepthSupport support =
          DepthConsistency(view.depth, view.intrinsics, pose_models[object], refined.cam_from_model,
                           options.depth_tolerance_mm * 1e-3,
                           [&](size_t pixel) { return segmentation.mask[pixel] != 0; });
      const double support_fraction = std::isnan(support.fraction) ? 0 : support.fraction;
      const double coverage = support.region_coverage();
      const double score =
          verification.inlier_fraction * (options.min_depth_support > 0 ? support_fraction : 1.0);
      // The candidate the model explains best (ties: the larger, which comes first).
      if (!best.found || score > best.score) {
        best.found = true;
        best.cam_from_model = refined.cam_from_model;
        best.verification = verification;
        best.support = support;
        best.accepted = (!options.validation.enabled || verification.accepted) &&
                        support_fraction >= options.min_depth_support &&
                        !(coverage < options.min_colour_coverage);
        best.score = score;
        best.icp_iterations = refined.iterations;
        best.points = candidate.points.size();
      }
    }
    outcome.pose_ms += timer.ElapsedMs();
    results.push_back(best);
  }
  // Accepted classes first, each group by inlier fraction.
  std::stable_sort(results.begin(), results.end(), [](const ClassResult& a, const ClassResult& b) {
    if (a.found != b.found) return a.found;
    if (a.accepted != b.accepted) return a.accepted;
    return a.score > b.score;
  });
  for (const ClassResult& r : results)
    if (r.found) outcome.ranked.push_back(r.object);
  if (outcome.ranked.empty()) {
    outcome.message = fmt::format(
        "no foreground component of at least {} depth points matches the colour model{}",
        options.min_points, known ? "" : " of any class");
    return outcome;
  }
  const ClassResult& top = results.front();
  outcome.cam_from_model = top.cam_from_model;
  outcome.inlier_fraction = top.verification.inlier_fraction;
  outcome.depth_support = top.support.fraction;
  outcome.colour_coverage = top.support.region_coverage();
  outcome.accepted = top.accepted;
  outcome.icp_iterations = top.icp_iterations;
  outcome.points = top.points;
  if (!outcome.accepted)
    outcome.message = fmt::format(
        "validation: inlier fraction {:.3f} (min {}), depth support {:.3f} (min {}), "
        "colour coverage {:.3f} (min {})",
        outcome.inlier_fraction, options.validation.min_inlier_fraction, outcome.depth_support,
        options.min_depth_support, outcome.colour_coverage, options.min_colour_coverage);
  return outcome;
}

namespace {

// A descriptors[] entry {"type": "scaling_series", ...}.
using ScalingSeriesSpec = TypedOptions<ScalingSeriesPipelineOptions>;

class ScalingSeriesPipeline : public Pipeline {
 public:
  explicit ScalingSeriesPipeline(const PipelineContext& context) : context_(context) {
    ScalingSeriesSpec spec;
    ReadOptions(Document{}, context.descriptor_entry().options, "", &spec);
    options_ = spec.options;
  }

  PipelineNeeds needs() const override {
    PipelineNeeds needs;
    needs.colour = true;
    needs.whole_image = true;  // its own segmentation, by colour, on the image
    needs.distance_fields = true;
    return needs;
  }

  TrainInfo Train(TrainingStore* store) override {
    // The colour models depend on the row's options and on what renders the training views.
    const ExperimentOptions& o = context_.options();
    const CacheKey key{
        "colour_models",
        {context_.descriptor_entry().options, WriteOptions(o.train), WriteOptions(o.camera),
         WriteOptions(o.render), WriteOptions(o.lighting), o.seed}};
    models_ = store->Shared<ScalingSeriesModels>(key, [&] {
      return std::make_shared<const ScalingSeriesModels>(
          TrainScalingSeriesModels(o, *context_.catalog, options_, store->settings().threads));
    });
    return models_->info;
  }

  TrialOutcome Run(const TrialInput& input) const override {
    TrialOutcome outcome;
    // Its own segmentation (by colour, on the image): the preprocessed points are not used.
    if (input.observation->view == nullptr) {
      outcome.Fail(
          "the scaling_series pipeline needs rendered views (test.sampler is \"surface\")");
      return outcome;
    }
    const ObjectModels& models = *context_.models;
    const ScalingSeriesOutcome found = RunScalingSeriesPipeline(
        options_, context_.descriptor_entry().pose.scaling_series, *models_, models.pose,
        models.fields, *input.observation->view, input.true_object, input.seed);
    outcome.feature_ms = found.segment_ms;
    outcome.pose_ms = found.pose_ms;
    outcome.icp_iterations = found.icp_iterations;
    outcome.inlier_fraction = found.inlier_fraction;
    for (size_t object : found.ranked) outcome.hypotheses.push_back({object, TrialRow::kNaN});
    outcome.cam_from_model = found.cam_from_model;
    if (!found.cam_from_model) {
      // In a capture, finding nothing of the object's colour is an answer: "not here".
      if (input.scene) {
        outcome.status = TrialStatus::kNotFound;
        outcome.message = found.message;
      } else {
        outcome.Fail(found.message);
      }
    } else if (!found.accepted) {
      outcome.status = TrialStatus::kRejected;
      outcome.message = found.message;
    }
    return outcome;
  }

 private:
  PipelineContext context_;
  ScalingSeriesPipelineOptions options_;
  std::shared_ptr<const ScalingSeriesModels> models_;
};

}  // namespace

PipelineRegistration ScalingSeriesPipelineRegistration() {
  PipelineRegistration registration;
  registration.name = kScalingSeriesType;
  registration.entry_type = kScalingSeriesType;
  registration.read_options = [](const Document& document, const nlohmann::json& spec,
                                 const std::string& key) {
    ScalingSeriesSpec parsed;
    ReadOptions(document, spec, key, &parsed);
    return WriteOptions(parsed);
  };
  registration.option_docs = [](const std::string& prefix) {
    return DocumentOptions<ScalingSeriesPipelineOptions>(prefix);
  };
  registration.needs_images = true;
  registration.create = [](const PipelineContext& context) -> std::unique_ptr<Pipeline> {
    return std::make_unique<ScalingSeriesPipeline>(context);
  };
  return registration;
}

}  // namespace evalrun
