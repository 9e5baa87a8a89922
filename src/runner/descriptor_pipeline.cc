#include "runner/descriptor_pipeline.h"

#include <algorithm>
#include <map>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "pose/estimate.h"
#include "pose/multi_start.h"
#include "pose/render_compare.h"
#include "runner/image_trials.h"
#include "runner/training_store.h"
#include "util/log.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

// A trained classifier and what training it took.
struct TrainedClassifier {
  std::shared_ptr<const Classifier> classifier;  // null for nearest neighbour
  double seconds = 0;
};

// Trains the classifier `options` ask for on `database`; null for nearest neighbour.
std::shared_ptr<const Classifier> TrainClassifier(const MatcherOptions& options,
                                                  const Database& database) {
  switch (options.classifier) {
    case ClassifierType::kNearestNeighbour:
      return nullptr;
    case ClassifierType::kLsm:
      return TrainLsm(database, options.lsm);
    case ClassifierType::kSvm:
      return TrainSvm(database, options.svm);
  }
  return nullptr;
}

// Objects ranked by the classifier, best first (higher score; ties to the lower object id).
// A signature of several histograms (OUR-CVFH's SGURFs) ranks each and keeps every object's
// best score: the same "best over the query's histograms" rule as the matcher's distances.
std::vector<std::pair<int32_t, float>> RankObjects(const Classifier& classifier,
                                                   const std::vector<std::vector<float>>& query) {
  std::map<int32_t, float> best;
  for (const std::vector<float>& histogram : query) {
    for (const auto& [object, score] : classifier.Rank(Bins(histogram))) {
      auto [it, inserted] = best.emplace(object, score);
      if (!inserted && score > it->second) it->second = score;
    }
  }
  std::vector<std::pair<int32_t, float>> ranked(best.begin(), best.end());
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return ranked;
}

// The matcher options a nearest-neighbour matcher depends on: rows that differ only in their
// classifier share one matcher.
nlohmann::json NearestNeighbourKey(MatcherOptions options) {
  const MatcherOptions defaults;
  options.classifier = defaults.classifier;
  options.lsm = defaults.lsm;
  options.svm = defaults.svm;
  return WriteOptions(options);
}

Eigen::Vector3f Centroid(const PointSet& points) {
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const auto& p : points.xyz) centroid += p;
  return centroid / static_cast<float>(points.size());
}

}  // namespace

PipelineNeeds DescriptorPipeline::needs() const {
  PipelineNeeds needs;
  needs.colour = entry().descriptor->uses_color();
  needs.distance_fields = entry().pose.initial == InitialPoseMethod::kScalingSeries;
  return needs;
}

void DescriptorPipeline::RequestTraining(TrainingStore* store) const {
  store->Request(*context_.condition, entry());
}

TrainInfo DescriptorPipeline::Train(TrainingStore* store) {
  trained_ = store->Database(entry());
  const MatcherOptions& options = entry().matcher;
  const std::string& key = trained_->key;
  // Built by the first row that needs it (its label seeds a randomised matcher).
  matcher_ = store->Shared<Matcher>(
      {"matcher", {key, NearestNeighbourKey(options)}}, [&]() -> std::shared_ptr<const Matcher> {
        return CreateMatcher(options, trained_->database, entry().descriptor->default_distance(),
                             DeriveSeed(context_.options().seed, {"matcher", entry().label}),
                             context_.threads);
      });
  // Once per trained database and classifier options, like the matcher.
  const std::shared_ptr<const TrainedClassifier> classifier =
      store->Shared<TrainedClassifier>({"classifier", {key, WriteOptions(options)}}, [&] {
        auto trained = std::make_shared<TrainedClassifier>();
        if (options.classifier == ClassifierType::kNearestNeighbour) return trained;
        Timer timer;
        trained->classifier = TrainClassifier(options, *trained_->database);
        trained->seconds = timer.ElapsedSeconds();
        Log(LogLevel::kInfo, "{}: {} trained on {} entries in {:.3f} s", entry().label,
            trained->classifier->name(), trained_->database->size(), trained->seconds);
        return trained;
      });
  classifier_ = classifier->classifier;
  TrainInfo info = trained_->info;
  info.classifier_seconds = classifier->seconds;
  return info;
}

TrialOutcome DescriptorPipeline::Run(const TrialInput& input) const {
  TrialOutcome outcome;
  if (input.observation->points.empty()) {
    outcome.Fail("empty view: no object points after preprocessing");
    return outcome;
  }
  try {
    const Signature& signature = Describe(input, &outcome);
    const Matched matched = Match(input, signature, &outcome);
    const std::vector<float> yaw_query = Localise(input, signature, matched, &outcome);
    EstimatePose(input, signature, matched, yaw_query, &outcome);
  } catch (const DescriptorError& e) {
    outcome.Fail(e.what());
  } catch (const std::logic_error&) {
    throw;  // a broken invariant is a bug, not a trial result
  } catch (const std::runtime_error& e) {
    outcome.Fail(e.what());  // e.g. PCL reporting a degenerate input
  }
  return outcome;
}

const Signature& DescriptorPipeline::Describe(const TrialInput& input,
                                              TrialOutcome* outcome) const {
  std::vector<SignatureMemo::Entry>& memo = input.signatures->entries;
  auto known = std::find_if(memo.begin(), memo.end(), [&](const SignatureMemo::Entry& e) {
    return e.owner == trained_.get();
  });
  if (known == memo.end()) {
    SignatureMemo::Entry fresh{trained_.get(), {}, 0, {}};
    Timer timer;
    try {
      fresh.signature = trained_->descriptor->Compute(*input.observation);
    } catch (const DescriptorError& e) {
      fresh.error = e.what();
    }
    fresh.ms = timer.ElapsedMs();
    memo.push_back(std::move(fresh));
    known = memo.end() - 1;
  }
  outcome->feature_ms = known->ms;
  if (!known->error.empty()) throw DescriptorError(known->error);
  if (known->signature.empty()) throw DescriptorError("the descriptor returned no histogram");
  return known->signature;
}

DescriptorPipeline::Matched DescriptorPipeline::Match(const TrialInput& input,
                                                      const Signature& signature,
                                                      TrialOutcome* outcome) const {
  const ExperimentOptions& options = context_.options();
  const Matcher& matcher = *matcher_;
  const Database& database = matcher.database();
  const size_t k = static_cast<size_t>(std::max(entry().matcher.k, options.metrics.top_k));
  std::vector<Hypothesis> ranked;
  Matched matched;
  Timer timer;
  if (classifier_ != nullptr) {
    const std::vector<std::pair<int32_t, float>> scores =
        RankObjects(*classifier_, signature.histograms);
    outcome->match_ms = timer.ElapsedMs();
    if (scores.empty()) throw DescriptorError("the classifier ranked no object");
    for (size_t i = 0; i < scores.size() && i < k; ++i)
      ranked.push_back({static_cast<size_t>(scores[i].first), scores[i].second});
    // The pose needs a training view of the predicted object: its nearest one. A search for
    // the best view of every object (k = all objects) finds it; that costs about a full scan
    // of the database (little pruning), which the pose time includes.
    timer.Restart();
    const std::vector<::evalrun::Match> views = matcher.Search(
        signature.histograms, static_cast<size_t>(database.object_count()), MatchGroup::kObject);
    const auto it = std::find_if(views.begin(), views.end(), [&](const ::evalrun::Match& m) {
      return database.label(m.entry).object == scores.front().first;
    });
    if (it == views.end())
      throw DescriptorError("no training view of the predicted object for the pose");
    matched.best = *it;
    matched.pose_search_ms = timer.ElapsedMs();
  } else {
    const std::vector<::evalrun::Match> matches =
        matcher.Search(signature.histograms, k, MatchGroup::kObject);
    outcome->match_ms = timer.ElapsedMs();
    if (matches.empty()) throw DescriptorError("the matcher found no match");
    for (const ::evalrun::Match& m : matches)
      ranked.push_back({static_cast<size_t>(database.label(m.entry).object), m.distance});
    matched.best = matches.front();
  }
  // Untimed: a measurement of the descriptor, not a stage of the pipeline.
  if (options.metrics.truth_distance && input.true_object != TrialInput::kNoObject) {
    const std::vector<::evalrun::Match> per_object = matcher.Search(
        signature.histograms, static_cast<size_t>(database.object_count()), MatchGroup::kObject);
    for (const ::evalrun::Match& m : per_object)
      if (static_cast<size_t>(database.label(m.entry).object) == input.true_object) {
        outcome->truth_distance = m.distance;
        break;
      }
  }
  matched.label = database.label(matched.best.entry);
  outcome->hypotheses = std::move(ranked);
  return matched;
}

std::vector<float> DescriptorPipeline::Localise(const TrialInput& input, const Signature& signature,
                                                const Matched& matched,
                                                TrialOutcome* outcome) const {
  (void)input, (void)matched, (void)outcome;
  return signature.histograms.front();
}

void DescriptorPipeline::EstimatePose(const TrialInput& input, const Signature& signature,
                                      const Matched& matched, const std::vector<float>& yaw_query,
                                      TrialOutcome* outcome) const {
  const ExperimentOptions& options = context_.options();
  const PoseOptions& pose = entry().pose;
  const ObjectModels& models = *context_.models;
  const Observation& observation = *input.observation;
  const EntryLabel& label = matched.label;
  Timer timer;
  const TrainingView& train_view = trained_->views[label.object][label.view];
  const Eigen::Vector3f centroid = Centroid(observation.points);
  InitialPose initial =
      EstimateInitialPose(pose.initial, train_view, label.histogram, centroid, signature.frames,
                          signature.frame_valid, matched.best.query_histogram);
  const PoseModel& predicted_model = models.pose[label.object];
  std::vector<Pose> starts;  // refined each; the best verified fit is kept
  if (pose.initial == InitialPoseMethod::kScalingSeries) {
    starts = EstimateScalingSeries(observation.points.xyz, centroid, *models.fields[label.object],
                                   pose.scaling_series, input.seed)
                 .modes;
  } else if (pose.initial == InitialPoseMethod::kYawVote) {
    if (trained_->descriptor->default_distance() != DistanceType::kIntersection)
      throw DescriptorError(
          fmt::format("pose.initial yaw_vote needs a histogram-intersection descriptor (cch, "
                      "xy_histogram), found {}",
                      trained_->descriptor->name()));
    const YawPose yaw = EstimateYawPose(*trained_->database, trained_->views, label.object,
                                        yaw_query, centroid, pose.yaw);
    initial.cam_from_model = yaw.cam_from_model;
    outcome->image.yaw_confidence = yaw.estimate.confidence;
  }
  if (starts.empty())
    starts = initial.from_frame || pose.initial == InitialPoseMethod::kYawVote
                 ? std::vector<Pose>{initial.cam_from_model}
                 : RollStarts(initial.cam_from_model, centroid, pose.roll_starts);
  // Several starts (the series' modes) are told apart by the inlier fraction, computed at the
  // verification distance even when verification is off.
  VerifyOptions fit_options = options.verify;
  fit_options.enabled = options.verify.enabled || starts.size() > 1;
  BestRefinement best =
      RefineBestOf(observation.points, predicted_model, starts, pose.refine, fit_options);
  RefineResult& refined = best.refined;
  Verification& verification = best.verification;
  if (!options.verify.enabled && fit_options.enabled)
    verification = VerifyPose(PointSet{}, predicted_model, Pose{}, options.verify);
  // Render-and-compare: the search (pose.render_refine) and the gate (verify.render_compare)
  // score with one renderer and one comparison.
  const RenderCompareOptions& compare = options.verify.render_compare;
  std::optional<RenderComparison> comparison;
  if (input.renderer != nullptr && observation.view != nullptr &&
      (compare.enabled || pose.render_refine.enabled)) {
    // Hypotheses are drawn with the renderer's camera: the view must have been taken by it.
    const Intrinsics& camera = input.renderer->intrinsics();
    const Intrinsics& seen = observation.view->intrinsics;
    if (!(seen == camera))
      throw DescriptorError(fmt::format(
          "render-and-compare needs the test view from the camera ({}x{} pixels, fx {}), "
          "found {}x{} pixels, fx {} (a resolution perturbation?)",
          camera.width, camera.height, camera.fx, seen.width, seen.height, seen.fx));
    // The predicted model under the training light: the scene's light is not known.
    thread_local RenderedView hypothesis;
    const ObjectModel& predicted_object =
        context_.catalog->objects[static_cast<size_t>(label.object)];
    const RenderComparer comparer(*observation.view, observation.view->mask, compare);
    const PoseScorer scorer = [&](const Pose& cam_from_model) {
      input.renderer->Render(predicted_object, cam_from_model, options.lighting, &hypothesis);
      return comparer.Compare(hypothesis);
    };
    if (pose.render_refine.enabled && refined.ok) {
      std::vector<RefineResult> half_turns;  // per axis, in the order tried
      const PoseRealigner realign = [&](const Pose& cam_from_model) {
        half_turns.push_back(
            RefinePose(observation.points, predicted_model, cam_from_model, pose.refine));
        return half_turns.back().ok ? half_turns.back().cam_from_model : cam_from_model;
      };
      const RenderRefineResult searched = RefineByRendering(
          refined.cam_from_model, models.axes[label.object], scorer, realign, pose.render_refine);
      // The ICP columns describe the refinement the search started from: the winning half
      // turn's own, when one won and its ICP succeeded.
      const size_t turn = static_cast<size_t>(searched.half_turn);
      if (searched.half_turn >= 0 && turn < half_turns.size() && half_turns[turn].ok)
        refined = std::move(half_turns[turn]);
      refined.cam_from_model = searched.cam_from_model;
      comparison = searched.comparison;
      verification =
          VerifyPose(observation.points, predicted_model, refined.cam_from_model, options.verify);
    } else {
      comparison = scorer(refined.cam_from_model);
    }
    outcome->render_score = comparison->score;
  }
  outcome->icp_iterations = refined.iterations;
  if (refined.correspondences > 0) outcome->icp_rmse_mm = refined.rmse_mm;
  outcome->cam_from_model = refined.cam_from_model;
  if (!refined.ok) {
    outcome->status = TrialStatus::kRefineFailed;
    outcome->message = refined.message;
  }
  outcome->inlier_fraction = verification.inlier_fraction;
  outcome->pose_ms = matched.pose_search_ms + timer.ElapsedMs();
  if (!verification.accepted) {
    outcome->status = TrialStatus::kRejected;
    outcome->message =
        fmt::format("inlier fraction {:.3f} below verify.min_inlier_fraction {}",
                    verification.inlier_fraction, options.verify.min_inlier_fraction);
  } else if (compare.enabled && comparison && !comparison->accepted) {
    outcome->status = TrialStatus::kRejected;
    outcome->message = fmt::format(
        "render-and-compare score {:.3f} (geometric {:.3f}, photometric {:.3f}) below "
        "verify.render_compare.min_score {}",
        comparison->score, comparison->geometric, comparison->photometric, compare.min_score);
  }
}

PipelineRegistration DescriptorPipelineRegistration() {
  return DescriptorBasedRegistration<DescriptorPipeline>("descriptor");
}

}  // namespace evalrun
