#include "runner/run.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>

#include <fmt/format.h>

#include "config/fields.h"
#include "match/classifier.h"
#include "match/matcher.h"
#include "metrics/model_distance.h"
#include "metrics/score.h"
#include "pose/estimate.h"
#include "pose/render_compare.h"
#include "preprocess/backproject.h"
#include "preprocess/pipeline.h"
#include "preprocess/view_io.h"
#include "render/renderer.h"
#include "runner/progress.h"
#include "runner/scaling_series_pipeline.h"
#include "runner/scene_select.h"
#include "runner/scene_source.h"
#include "runner/surface.h"
#include "runner/training.h"
#include "util/error.h"
#include "util/hash.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/random.h"
#include "util/timer.h"

namespace evalrun {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// One (condition, object, test view): rendered, perturbed and preprocessed once, then run
// through every descriptor. A scene (config `scenes`) is a test case whose view is the index
// of its file and whose object is its ground truth (kNoObject without one).
struct TestCase {
  static constexpr size_t kNoObject = static_cast<size_t>(-1);
  size_t condition;
  size_t object;
  int view;
  ViewPoint view_point;
  bool scene = false;
};

// Which rows RunDescriptors produces: a scene runs its descriptors per cluster and the Scaling
// Series pipeline (its own colour segmentation) once on the whole image.
enum class RowKinds { kAll, kDescriptors, kScalingSeries };

// What every trial of one condition shares.
struct ConditionState {
  Experiment experiment;
  std::vector<nlohmann::json> values;
  std::vector<std::shared_ptr<const TrainedDescriptor>> trained;  // per descriptor
  std::vector<std::shared_ptr<const Matcher>> matchers;           // per descriptor
  // Per descriptor; null where the entry's matcher.classifier is nn.
  std::vector<std::shared_ptr<const Classifier>> classifiers;
  // Per descriptor; set for the scaling_series pipeline rows only (which have no trained
  // descriptor, matcher or classifier).
  std::vector<std::shared_ptr<const ScalingSeriesModels>> scaling_series;
};

// What every trial shares, per catalog object, built once.
struct ObjectModels {
  std::vector<PoseModel> pose;
  std::vector<MetricModel> metric;
  std::vector<ModelAxes> axes;  // of each PoseModel: render_refine's turns, depth_window's band
  // For Scaling Series (pipeline rows and pose.initial "scaling_series"); empty otherwise.
  std::vector<std::unique_ptr<const DistanceField>> fields;
};

// A trained classifier and what training it took.
struct TrainedClassifier {
  std::shared_ptr<const Classifier> classifier;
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

// The journal: a header line naming the run, then one line per finished test case. Lines are
// appended and flushed one at a time, so a kill loses at most the line being written, which
// resume ignores.
class Journal {
 public:
  // Reads an existing journal (only with `resume`: otherwise it is an error, so an unfinished
  // run is never overwritten by accident). Nothing is written until Open.
  Journal(const std::string& path, const nlohmann::json& header, bool resume,
          std::map<int64_t, std::vector<TrialRow>>* finished)
      : path_(path), header_(header) {
    std::error_code ec;
    exists_ = std::filesystem::exists(path, ec);
    if (exists_ && !resume)
      throw InputError(path +
                       ": an unfinished run left this journal: pass --resume to continue it, "
                       "or delete it (or choose another --out) to start over");
    if (exists_) Read(header, finished);
  }
  // Called once training succeeded: a run refused before its first trial leaves no journal.
  void Open() {
    file_ = std::fopen(path_.c_str(), exists_ ? "ab" : "wb");
    if (file_ == nullptr) throw InputError(path_ + ": cannot write the journal");
    if (!exists_) Append(header_.dump());
    if (needs_newline_) std::fputc('\n', file_);  // after a line a kill cut short
  }
  ~Journal() {
    if (file_ != nullptr) std::fclose(file_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  void Record(int64_t test_case, const std::vector<TrialRow>& rows) {
    nlohmann::json line{{"test_case", test_case}, {"rows", nlohmann::json::array()}};
    for (const TrialRow& row : rows) line["rows"].push_back(row.ToJson());
    std::lock_guard<std::mutex> lock(mutex_);
    Append(line.dump());
  }

 private:
  void Append(const std::string& line) {
    if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() ||
        std::fputc('\n', file_) == EOF || std::fflush(file_) != 0)
      throw std::runtime_error(path_ + ": cannot append to the journal (disk full?)");
  }

  void Read(const nlohmann::json& header, std::map<int64_t, std::vector<TrialRow>>* finished) {
    std::ifstream in(path_);
    std::string line;
    if (!std::getline(in, line)) return;  // empty: killed before the header; start afresh
    nlohmann::json found = nlohmann::json::parse(line, nullptr, false);
    for (const char* key : {"config_hash", "shard"}) {
      if (found.is_discarded() || !found.contains(key) || found[key] != header[key])
        throw InputError(fmt::format(
            "{}: {}: expected {} (this run), found {}: the journal belongs to another run; "
            "choose another --out or delete it",
            path_, key, header[key].dump(),
            found.is_discarded() || !found.contains(key) ? "none" : found[key].dump()));
    }
    size_t skipped = 0;
    while (std::getline(in, line)) {
      nlohmann::json entry = nlohmann::json::parse(line, nullptr, false);
      try {
        std::vector<TrialRow> rows;
        for (const auto& row : entry.at("rows")) rows.push_back(TrialRow::FromJson(row));
        (*finished)[entry.at("test_case").get<int64_t>()] = std::move(rows);
      } catch (const nlohmann::json::exception&) {
        ++skipped;  // the line a kill cut short: its test case runs again
      }
    }
    if (skipped > 0)
      Log(LogLevel::kWarning, "{}: {} incomplete line(s) ignored; those trials run again", path_,
          skipped);
    // A cut line has no newline: start appending on a fresh line.
    std::ifstream tail(path_, std::ios::binary | std::ios::ate);
    if (tail.tellg() > 0) {
      tail.seekg(-1, std::ios::end);
      if (tail.get() != '\n') needs_newline_ = true;
    }
  }

  std::string path_;
  nlohmann::json header_;
  bool exists_ = false;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
  bool needs_newline_ = false;
};

// Runs every descriptor (of `kinds`) on one prepared test view. Without a true object
// (test.object kNoObject: a scene without ground truth) or pose, the rows record what was
// predicted and leave the scores at their defaults (a known object without a pose scores the
// recognition only). `has_color` false (a capture without colour) fails the rows of descriptors
// that read colour. `renderer` (the trial thread's) re-renders the final pose for
// verify.render_compare; null (whole-object observations, scenes) skips that check.
std::vector<TrialRow> RunDescriptors(const ConditionState& condition, const Catalog& catalog,
                                     const ObjectModels& models, const TestCase& test,
                                     const Observation& observation,
                                     const std::optional<Pose>& gt_cam_from_model,
                                     const TrialRow& base, RowKinds kinds = RowKinds::kAll,
                                     bool has_color = true, Renderer* renderer = nullptr) {
  const ExperimentOptions& options = condition.experiment.options;
  const bool has_truth = test.object != TestCase::kNoObject;
  const std::string truth_id = has_truth ? catalog.objects[test.object].id : std::string();
  const std::vector<PoseModel>& pose_models = models.pose;
  const std::vector<MetricModel>& metric_models = models.metric;
  const uint64_t pose_seed = DeriveSeed(
      options.seed, {"scaling-series", has_truth ? truth_id : "scene", std::to_string(test.view)});
  auto score = [&](TrialRow* row, const std::vector<std::string>& ranked, const Pose& pose) {
    row->SetEstimatedPose(pose);
    if (!has_truth) return;
    if (!gt_cam_from_model) {
      const auto found = std::find(ranked.begin(), ranked.end(), truth_id);
      row->rank = found == ranked.end() ? 0 : static_cast<int>(found - ranked.begin()) + 1;
      row->correct = row->rank == 1;
      return;
    }
    const TrialScore trial =
        ScoreTrial(truth_id, ranked, std::optional<Pose>(pose), *gt_cam_from_model,
                   metric_models[test.object], options.metrics.success);
    row->rank = trial.rank;
    row->correct = trial.correct;
    row->pose_ok = trial.pose_ok;
    if (trial.errors) {
      row->rot_err_deg = trial.errors->rot_err_deg;
      row->trans_err_mm = trial.errors->trans_err_mm;
      row->yaw_err_deg = trial.errors->yaw_err_deg;
      row->add_mm = trial.errors->add_mm;
      row->adds_mm = trial.errors->adds_mm;
    }
  };
  std::vector<TrialRow> rows;
  // Rows that share a trained descriptor (one descriptor, several classifiers) share its
  // signature: computed once, each row reporting the time it took.
  struct Computed {
    const TrainedDescriptor* trained;
    Signature signature;
    double ms;
    std::string error;  // the DescriptorError's message, when it failed
  };
  std::vector<Computed> computed;
  for (size_t d = 0; d < condition.experiment.descriptors.size(); ++d) {
    const DescriptorEntry& entry = condition.experiment.descriptors[d];
    if ((kinds == RowKinds::kDescriptors && entry.scaling_series != nullptr) ||
        (kinds == RowKinds::kScalingSeries && entry.scaling_series == nullptr))
      continue;
    TrialRow row = base;
    row.descriptor = entry.label;
    auto fail = [&](const std::string& message) {
      row.status = "failed";
      row.message = message;
    };
    const bool needs_color = entry.scaling_series != nullptr || entry.descriptor->uses_color();
    if (!has_color && needs_color) {
      fail(fmt::format("{} needs colour, and the scene has none (no rgb/rgba field or image)",
                       entry.label));
      rows.push_back(std::move(row));
      continue;
    }
    if (entry.scaling_series != nullptr) {
      // Its own segmentation (by colour, on the image): the preprocessed points are not used.
      if (observation.view == nullptr) {
        fail("the scaling_series pipeline needs rendered views (test.sampler is \"surface\")");
        rows.push_back(std::move(row));
        continue;
      }
      if (!has_truth) {
        fail("the scaling_series pipeline searches for the scene's object: give its `object`");
        rows.push_back(std::move(row));
        continue;
      }
      const PipelineOutcome outcome = RunScalingSeriesPipeline(
          *entry.scaling_series, entry.pose.scaling_series, *condition.scaling_series[d],
          pose_models, models.fields, *observation.view, test.object, pose_seed);
      row.t_feature_ms = outcome.segment_ms;
      row.t_pose_ms = outcome.pose_ms;
      row.icp_iterations = outcome.icp_iterations;
      row.inlier_fraction = outcome.inlier_fraction;
      std::vector<std::string> ranked;
      for (size_t o : outcome.ranked) ranked.push_back(catalog.objects[o].id);
      if (!ranked.empty()) row.predicted_object = ranked.front();
      if (outcome.cam_from_model) row.SetEstimatedPose(*outcome.cam_from_model);
      if (!outcome.cam_from_model) {
        fail(outcome.message);
      } else if (!outcome.accepted) {
        row.status = "rejected";
        row.message = outcome.message;
      } else {
        score(&row, ranked, *outcome.cam_from_model);
      }
      rows.push_back(std::move(row));
      continue;
    }
    if (observation.points.empty()) {
      fail("empty view: no object points after preprocessing");
      rows.push_back(std::move(row));
      continue;
    }
    try {
      const TrainedDescriptor* trained_descriptor = condition.trained[d].get();
      auto known = std::find_if(computed.begin(), computed.end(),
                                [&](const Computed& c) { return c.trained == trained_descriptor; });
      if (known == computed.end()) {
        Computed fresh{trained_descriptor, {}, 0, {}};
        Timer timer;
        try {
          fresh.signature = trained_descriptor->descriptor->Compute(observation);
        } catch (const DescriptorError& e) {
          fresh.error = e.what();
        }
        fresh.ms = timer.ElapsedMs();
        computed.push_back(std::move(fresh));
        known = computed.end() - 1;
      }
      row.t_feature_ms = known->ms;
      if (!known->error.empty()) throw DescriptorError(known->error);
      const Signature& signature = known->signature;
      if (signature.empty()) throw DescriptorError("the descriptor returned no histogram");
      Timer timer;

      timer.Restart();
      const Matcher& matcher = *condition.matchers[d];
      const size_t k = static_cast<size_t>(std::max(entry.matcher.k, options.metrics.top_k));
      std::vector<std::string> ranked;
      Match best;
      double pose_search_ms = 0;
      if (const Classifier* classifier = condition.classifiers[d].get()) {
        const std::vector<std::pair<int32_t, float>> scores =
            RankObjects(*classifier, signature.histograms);
        row.t_match_ms = timer.ElapsedMs();
        if (scores.empty()) throw DescriptorError("the classifier ranked no object");
        for (size_t i = 0; i < scores.size() && i < k; ++i)
          ranked.push_back(catalog.objects[static_cast<size_t>(scores[i].first)].id);
        row.match_distance = scores.front().second;
        // The pose needs a training view of the predicted object: its nearest one. A search
        // for the best view of every object (k = all objects) finds it; that costs about a
        // full scan of the database (little pruning), which t_pose_ms includes.
        timer.Restart();
        const std::vector<Match> views = matcher.Search(
            signature.histograms, static_cast<size_t>(matcher.database().object_count()),
            MatchGroup::kObject);
        const auto it = std::find_if(views.begin(), views.end(), [&](const Match& match) {
          return matcher.database().label(match.entry).object == scores.front().first;
        });
        if (it == views.end())
          throw DescriptorError("no training view of the predicted object for the pose");
        best = *it;
        pose_search_ms = timer.ElapsedMs();
      } else {
        const std::vector<Match> matches =
            matcher.Search(signature.histograms, k, MatchGroup::kObject);
        row.t_match_ms = timer.ElapsedMs();
        if (matches.empty()) throw DescriptorError("the matcher found no match");
        for (const Match& match : matches)
          ranked.push_back(catalog.objects[matcher.database().label(match.entry).object].id);
        best = matches.front();
        row.match_distance = best.distance;
      }
      // Untimed: a measurement of the descriptor, not a stage of the pipeline.
      if (options.metrics.truth_distance && has_truth) {
        const std::vector<Match> per_object = matcher.Search(
            signature.histograms, static_cast<size_t>(matcher.database().object_count()),
            MatchGroup::kObject);
        for (const Match& match : per_object)
          if (static_cast<size_t>(matcher.database().label(match.entry).object) == test.object) {
            row.truth_distance = match.distance;
            break;
          }
      }
      const EntryLabel& label = matcher.database().label(best.entry);
      row.predicted_object = ranked.front();
      const TrainedDescriptor& trained = *condition.trained[d];
      // The window search over the whole image (the CCH paper's segmentation; feature time).
      // Table I scores the search for the test object; the yaw vote describes a window of the
      // object predicted, which is the same search when the prediction is right.
      std::vector<float> yaw_query = signature.histograms.front();
      // Not in scenes: Table I scores the search against the object's mask, which a cluster
      // of a real capture does not have.
      if (options.localisation.enabled && observation.view != nullptr && !test.scene) {
        const std::optional<LocalisationOutcome> truth = LocaliseObject(
            *trained.descriptor, *trained.database, static_cast<int32_t>(test.object), truth_id,
            *observation.view, options.localisation);
        if (truth) {
          row.loc = truth->score.located ? 1 : 0;
          row.winnr = truth->score.window_rank;
          row.winsz = truth->score.window_size;
          row.integrity = truth->score.integrity;
          row.t_feature_ms += truth->ms;
        }
        using YawQuery = LocalisationOptions::YawQuery;
        if (truth && entry.pose.initial == InitialPoseMethod::kYawVote &&
            options.localisation.yaw_query != YawQuery::kMask) {
          const std::string& predicted = catalog.objects[static_cast<size_t>(label.object)].id;
          std::optional<LocalisationOutcome> search = truth;
          if (static_cast<size_t>(label.object) != test.object) {
            search = LocaliseObject(*trained.descriptor, *trained.database, label.object, predicted,
                                    *observation.view, options.localisation);
            row.t_feature_ms += search->ms;
          }
          const std::optional<PixelRect>& window =
              options.localisation.yaw_query == YawQuery::kPeakWindow ? search->peak_window
                                                                      : search->top_window;
          std::optional<std::vector<float>> cut;
          if (window && options.localisation.yaw_query == YawQuery::kDepthWindow) {
            // The predicted object's bounding radius about its centre: its depth extent.
            cut = DepthWindowSignatureFor(*trained.descriptor, *observation.view, *window,
                                          *search->peak_window, models.axes[label.object].radius);
          }
          if (cut)
            yaw_query = std::move(*cut);
          else if (window)
            yaw_query =
                WindowSignatureFor(*trained.descriptor, *observation.view, *window, predicted);
        }
      }

      timer.Restart();
      const TrainingView& train_view = trained.views[label.object][label.view];
      Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
      for (const auto& p : observation.points.xyz) centroid += p;
      centroid /= static_cast<float>(observation.points.size());
      InitialPose initial =
          EstimateInitialPose(entry.pose.initial, train_view, label.histogram, centroid,
                              signature.frames, signature.frame_valid, best.query_histogram);
      const PoseModel& predicted_model = pose_models[label.object];
      std::vector<Pose> starts;  // refined each; the best verified fit is kept
      if (entry.pose.initial == InitialPoseMethod::kScalingSeries) {
        starts =
            EstimateScalingSeries(observation.points.xyz, centroid, *models.fields[label.object],
                                  entry.pose.scaling_series, pose_seed)
                .modes;
      } else if (entry.pose.initial == InitialPoseMethod::kYawVote) {
        if (trained.descriptor->default_distance() != "intersection")
          throw DescriptorError(
              fmt::format("pose.initial yaw_vote needs a histogram-intersection descriptor (cch, "
                          "xy_histogram), found {}",
                          trained.descriptor->name()));
        const YawPose yaw = EstimateYawPose(*trained.database, trained.views, label.object,
                                            yaw_query, centroid, entry.pose.yaw);
        initial.cam_from_model = yaw.cam_from_model;
        row.yaw_confidence = yaw.estimate.confidence;
      }
      if (starts.empty())
        starts = initial.from_frame || entry.pose.initial == InitialPoseMethod::kYawVote
                     ? std::vector<Pose>{initial.cam_from_model}
                     : RollStarts(initial.cam_from_model, centroid, entry.pose.roll_starts);
      RefineResult refined;
      Verification verification;
      // Several starts (the series' modes) are told apart by the inlier fraction, computed at
      // the verification distance even when verification is off.
      VerifyOptions fit_options = options.verify;
      fit_options.enabled = options.verify.enabled || starts.size() > 1;
      for (size_t s = 0; s < starts.size(); ++s) {
        RefineResult attempt =
            RefinePose(observation.points, predicted_model, starts[s], entry.pose.refine);
        const Verification fit =
            VerifyPose(observation.points, predicted_model, attempt.cam_from_model, fit_options);
        if (s == 0 || fit.inlier_fraction > verification.inlier_fraction) {
          refined = std::move(attempt);
          verification = fit;
        }
      }
      if (!options.verify.enabled && fit_options.enabled)
        verification = VerifyPose(PointSet{}, predicted_model, Pose{}, options.verify);
      // Render-and-compare: the search (pose.render_refine) and the gate (verify.render_compare)
      // score with one renderer and one comparison.
      const RenderCompareOptions& compare = options.verify.render_compare;
      const bool can_render = renderer != nullptr && observation.view != nullptr;
      std::optional<RenderComparison> comparison;
      if (can_render && (compare.enabled || entry.pose.render_refine.enabled)) {
        // Hypotheses are drawn with the renderer's camera: the view must have been taken by it.
        const Intrinsics& camera = renderer->intrinsics();
        const Intrinsics& seen = observation.view->intrinsics;
        if (!(seen == camera))
          throw DescriptorError(fmt::format(
              "render-and-compare needs the test view from the camera ({}x{} pixels, fx {}), "
              "found {}x{} pixels, fx {} (a resolution perturbation?)",
              camera.width, camera.height, camera.fx, seen.width, seen.height, seen.fx));
        // The predicted model under the training light: the scene's light is not known.
        thread_local RenderedView hypothesis;
        const ObjectModel& predicted_object = catalog.objects[static_cast<size_t>(label.object)];
        const RenderComparer comparer(*observation.view, observation.view->mask, compare);
        const PoseScorer scorer = [&](const Pose& cam_from_model) {
          renderer->Render(predicted_object, cam_from_model, options.lighting, &hypothesis);
          return comparer.Compare(hypothesis);
        };
        if (entry.pose.render_refine.enabled && refined.ok) {
          std::vector<RefineResult> half_turns;  // per axis, in the order tried
          const PoseRealigner realign = [&](const Pose& cam_from_model) {
            half_turns.push_back(
                RefinePose(observation.points, predicted_model, cam_from_model, entry.pose.refine));
            return half_turns.back().ok ? half_turns.back().cam_from_model : cam_from_model;
          };
          const RenderRefineResult searched =
              RefineByRendering(refined.cam_from_model, models.axes[label.object], scorer, realign,
                                entry.pose.render_refine);
          // The ICP columns describe the refinement the search started from: the winning half
          // turn's own, when one won and its ICP succeeded.
          if (searched.half_turn >= 0 &&
              static_cast<size_t>(searched.half_turn) < half_turns.size() &&
              half_turns[static_cast<size_t>(searched.half_turn)].ok)
            refined = std::move(half_turns[static_cast<size_t>(searched.half_turn)]);
          refined.cam_from_model = searched.cam_from_model;
          comparison = searched.comparison;
          verification = VerifyPose(observation.points, predicted_model, refined.cam_from_model,
                                    options.verify);
        } else {
          comparison = scorer(refined.cam_from_model);
        }
        row.render_score = comparison->score;
      }
      row.icp_iterations = refined.iterations;
      if (refined.correspondences > 0) row.icp_rmse_mm = refined.rmse_mm;
      row.SetEstimatedPose(refined.cam_from_model);
      if (!refined.ok) {
        row.status = "refine_failed";
        row.message = refined.message;
      }
      row.inlier_fraction = verification.inlier_fraction;
      row.t_pose_ms = pose_search_ms + timer.ElapsedMs();
      if (!verification.accepted) {
        row.status = "rejected";
        row.message = fmt::format("inlier fraction {:.3f} below verify.min_inlier_fraction {}",
                                  verification.inlier_fraction, options.verify.min_inlier_fraction);
        rows.push_back(std::move(row));
        continue;
      }
      if (compare.enabled && comparison && !comparison->accepted) {
        row.status = "rejected";
        row.message = fmt::format(
            "render-and-compare score {:.3f} (geometric {:.3f}, photometric {:.3f}) below "
            "verify.render_compare.min_score {}",
            comparison->score, comparison->geometric, comparison->photometric, compare.min_score);
        rows.push_back(std::move(row));
        continue;
      }
      score(&row, ranked, refined.cam_from_model);
    } catch (const DescriptorError& e) {
      fail(e.what());
    } catch (const std::logic_error&) {
      throw;  // a broken invariant is a bug, not a trial result
    } catch (const std::runtime_error& e) {
      fail(e.what());  // e.g. PCL reporting a degenerate input
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// One scene of the config's `scenes`: loaded, segmented into clusters, every cluster run
// through the descriptor pipelines (detection rows), the Scaling Series pipeline once on the
// whole image, and per pipeline the scene's row (SelectSceneRow). A scene that cannot be read
// fails its rows with the reason; the run goes on.
std::vector<TrialRow> RunSceneCase(const ConditionState& condition, const Catalog& catalog,
                                   const ObjectModels& models, const TestCase& test,
                                   const TrialRow& scene_base) {
  const ExperimentOptions& options = condition.experiment.options;
  const SceneSourceOptions& scenes = options.scenes;
  const SceneFileOptions& file = scenes.files[static_cast<size_t>(test.view)];
  const std::string config_dir =
      std::filesystem::path(condition.experiment.config_path).parent_path().string();
  TrialRow base = scene_base;
  base.object = file.object;
  std::vector<TrialRow> rows;
  Timer timer;
  LoadedScene scene;
  try {
    scene = LoadScene(file, config_dir);
  } catch (const InputError& e) {
    Log(LogLevel::kWarning, "{}", e.what());
    for (const DescriptorEntry& entry : condition.experiment.descriptors) {
      TrialRow row = base;
      row.descriptor = entry.label;
      row.status = "failed";
      row.message = e.what();
      rows.push_back(std::move(row));
    }
    return rows;
  }
  base.t_render_ms = timer.ElapsedMs();  // reading the capture stands in for rendering it
  timer.Restart();
  const SceneClusters clusters = ClusterScene(scene, scenes);
  const bool has_truth = test.object != TestCase::kNoObject;
  const int truth_cluster =
      TruthCluster(clusters, scene.view.intrinsics, file,
                   has_truth ? models.pose[test.object].points() : std::vector<Eigen::Vector3f>{});
  const std::optional<Pose> truth_pose = TruthPose(file);
  const double cluster_ms = timer.ElapsedMs();
  Log(LogLevel::kInfo, "{}: pinhole {}; {} clusters{}{}", scene.path, scene.pinhole_note,
      clusters.clusters.size(), clusters.plane_found ? " after removing a plane" : "",
      truth_cluster >= 0 ? fmt::format(", the object is cluster {}", truth_cluster) : "");

  // Each cluster is a test view of its own, with the scene's image and the cluster's mask.
  PreprocessOptions preprocess = options.preprocess;
  preprocess.segmentation.enabled = false;
  RenderedView cluster_view = scene.view;
  std::vector<std::vector<TrialRow>> per_row(condition.experiment.descriptors.size());
  std::vector<TrialRow> detections;
  for (size_t k = 0; k < clusters.clusters.size(); ++k) {
    timer.Restart();
    cluster_view.mask = clusters.clusters[k].mask;
    Observation observation;
    observation.points =
        Preprocess(scene.cloud, cluster_view.mask, scene.view.intrinsics, preprocess);
    observation.view = &cluster_view;
    observation.id = fmt::format("scene{}/cluster{}", test.view, k);
    TrialRow cluster_base = base;
    cluster_base.cluster = static_cast<int>(k);
    cluster_base.detection = true;
    cluster_base.points = observation.points.size();
    cluster_base.t_preprocess_ms = timer.ElapsedMs();
    base.t_preprocess_ms += cluster_base.t_preprocess_ms;
    std::vector<TrialRow> cluster_rows =
        observation.points.empty()
            ? std::vector<TrialRow>{}
            : RunDescriptors(condition, catalog, models, test, observation, truth_pose,
                             cluster_base, RowKinds::kDescriptors, scene.has_color);
    size_t next = 0;
    for (size_t d = 0; d < per_row.size(); ++d) {
      if (condition.experiment.descriptors[d].scaling_series != nullptr) continue;
      TrialRow row = cluster_base;
      if (next < cluster_rows.size()) {
        row = std::move(cluster_rows[next++]);
      } else {
        row.descriptor = condition.experiment.descriptors[d].label;
        row.status = "failed";
        row.message = "empty view: no object points after preprocessing";
      }
      per_row[d].push_back(row);
      detections.push_back(std::move(row));
    }
  }
  base.t_preprocess_ms += cluster_ms;
  // The Scaling Series pipeline segments the image by colour itself.
  cluster_view.mask = truth_cluster >= 0
                          ? clusters.clusters[static_cast<size_t>(truth_cluster)].mask
                          : std::vector<uint8_t>(scene.view.mask.size(), 0);
  Observation whole;
  whole.view = &cluster_view;
  whole.id = fmt::format("scene{}", test.view);
  std::vector<TrialRow> series = RunDescriptors(condition, catalog, models, test, whole, truth_pose,
                                                base, RowKinds::kScalingSeries, scene.has_color);
  size_t next_series = 0;
  for (size_t d = 0; d < per_row.size(); ++d) {
    if (condition.experiment.descriptors[d].scaling_series != nullptr) {
      rows.push_back(std::move(series[next_series++]));
      continue;
    }
    TrialRow scene_row = base;
    scene_row.descriptor = condition.experiment.descriptors[d].label;
    rows.push_back(SelectSceneRow(per_row[d], file.object, truth_cluster, scene_row));
  }
  for (TrialRow& row : detections) rows.push_back(std::move(row));
  return rows;
}

}  // namespace

RunResult RunExperiment(const Experiment& experiment, const Catalog& catalog,
                        const RunSettings& settings) {
  const ExperimentOptions& options = experiment.options;
  EVALRUN_CHECK(settings.shard_count >= 1 && settings.shard_index >= 0 &&
                    settings.shard_index < settings.shard_count,
                "shard index out of range");
  if (experiment.descriptors.empty())
    throw InputError(experiment.config_path +
                     ": descriptors: expected at least one descriptor, found none (known: " +
                     fmt::format("{}", fmt::join(DescriptorNames(), ", ")) + ")");
  RunResult result;
  result.threads = ResolveThreadCount(settings.threads);
  Timer wall;

  // The plan: conditions x objects x test views, in this order; a shard takes every
  // shard_count-th test case.
  std::vector<ConditionState> conditions;
  for (const auto& values : SweepConditions(options.sweep)) {
    ConditionState state;
    state.experiment = ApplyCondition(experiment, values);
    state.values = values;
    conditions.push_back(std::move(state));
  }
  std::vector<TestCase> plan;
  for (size_t c = 0; c < conditions.size(); ++c) {
    const ExperimentOptions& condition_options = conditions[c].experiment.options;
    const std::vector<SceneFileOptions>& scene_files = condition_options.scenes.files;
    for (size_t f = 0; f < scene_files.size(); ++f) {
      size_t truth = TestCase::kNoObject;
      if (!scene_files[f].object.empty()) {
        const auto it =
            std::find_if(catalog.objects.begin(), catalog.objects.end(),
                         [&](const ObjectModel& o) { return o.id == scene_files[f].object; });
        if (it == catalog.objects.end())
          throw InputError(fmt::format(
              "{}: scenes.files[{}].object: expected an object of the dataset, found '{}'",
              experiment.config_path, f, scene_files[f].object));
        truth = static_cast<size_t>(it - catalog.objects.begin());
      }
      plan.push_back({c, truth, static_cast<int>(f), ViewPoint{}, true});
    }
    if (!scene_files.empty()) continue;  // captures replace the rendered test views
    for (size_t o = 0; o < catalog.objects.size(); ++o) {
      // Test views do not depend on the condition unless it changes the test options: every
      // condition sees the same views (paired comparisons).
      Rng rng = MakeRng(condition_options.seed, {"views", "test", catalog.objects[o].id});
      const std::vector<ViewPoint> views = condition_options.test.Generate(rng);
      for (size_t v = 0; v < views.size(); ++v)
        plan.push_back({c, o, static_cast<int>(v), views[v], false});
    }
  }
  result.test_cases_total = plan.size();
  std::vector<size_t> mine;
  std::vector<bool> condition_needed(conditions.size(), false);
  for (size_t i = 0; i < plan.size(); ++i) {
    if (static_cast<int>(i % settings.shard_count) != settings.shard_index) continue;
    mine.push_back(i);
    condition_needed[plan[i].condition] = true;
  }
  result.test_cases = mine.size();

  // The journal first: a journal of another run fails before any training.
  std::map<int64_t, std::vector<TrialRow>> finished;
  std::unique_ptr<Journal> journal;
  if (!settings.out_folder.empty()) {
    const nlohmann::json header{
        {"config_hash", experiment.hash},
        {"shard", fmt::format("{}/{}", settings.shard_index + 1, settings.shard_count)},
        {"test_cases", plan.size()}};
    journal = std::make_unique<Journal>(settings.out_folder + "/" + kJournalFile, header,
                                        settings.resume, &finished);
  }
  for (auto it = finished.begin(); it != finished.end();) {
    const bool ours = it->first >= 0 && static_cast<size_t>(it->first) < plan.size() &&
                      static_cast<int>(it->first % settings.shard_count) == settings.shard_index;
    it = ours ? std::next(it) : finished.erase(it);
  }
  result.test_cases_resumed = finished.size();
  if (!finished.empty())
    Log(LogLevel::kInfo, "resuming: {} of {} test cases already done", finished.size(),
        mine.size());

  // Training: one database per distinct training key, shared by the conditions that agree on
  // everything training depends on (a sweep over test perturbations trains once).
  const size_t descriptor_count = experiment.descriptors.size();
  result.train.resize(conditions.size() * descriptor_count);
  std::map<std::string, std::shared_ptr<const TrainedDescriptor>> trained_by_key;
  std::map<std::string, std::shared_ptr<const Matcher>> matcher_by_key;
  std::map<std::string, TrainedClassifier> classifier_by_key;
  std::map<std::string, std::shared_ptr<const ScalingSeriesModels>> colour_models_by_key;
  TrainSettings train_settings;
  train_settings.threads = settings.threads;
  train_settings.cache_folder = settings.cache_folder;
  train_settings.progress = settings.progress;
  for (size_t c = 0; c < conditions.size(); ++c) {
    ConditionState& condition = conditions[c];
    if (!condition_needed[c]) continue;
    const std::vector<DescriptorEntry>& entries = condition.experiment.descriptors;
    EVALRUN_CHECK(entries.size() == descriptor_count, "a condition changed the descriptor list");
    std::vector<std::string> keys;
    std::vector<const DescriptorEntry*> missing;
    std::vector<std::string> missing_keys;
    for (const DescriptorEntry& entry : entries) {
      if (entry.scaling_series != nullptr) {
        keys.emplace_back();  // trains colour models below, not a database
        continue;
      }
      keys.push_back(TrainingKey(condition.experiment, catalog, entry));
      if (!trained_by_key.count(keys.back()) &&
          std::find(missing_keys.begin(), missing_keys.end(), keys.back()) == missing_keys.end()) {
        missing.push_back(&entry);
        missing_keys.push_back(keys.back());
      }
    }
    if (!missing.empty()) {
      std::vector<TrainedDescriptor> trained =
          TrainDescriptors(condition.experiment, catalog, missing, train_settings);
      for (size_t i = 0; i < trained.size(); ++i)
        trained_by_key[missing_keys[i]] =
            std::make_shared<const TrainedDescriptor>(std::move(trained[i]));
    }
    for (size_t d = 0; d < descriptor_count; ++d) {
      if (entries[d].scaling_series != nullptr) {
        // Colour models depend on the row's options and what renders the training views.
        const ExperimentOptions& o = condition.experiment.options;
        const std::string key = entries[d].options.dump() + WriteOptions(o.train).dump() +
                                WriteOptions(o.camera).dump() + WriteOptions(o.render).dump() +
                                WriteOptions(o.lighting).dump() + std::to_string(o.seed);
        auto& models = colour_models_by_key[key];
        if (models == nullptr)
          models = std::make_shared<const ScalingSeriesModels>(TrainScalingSeriesModels(
              condition.experiment.options, catalog, *entries[d].scaling_series, settings.threads));
        condition.trained.push_back(nullptr);
        condition.matchers.push_back(nullptr);
        condition.classifiers.push_back(nullptr);
        condition.scaling_series.push_back(models);
        result.train[c * descriptor_count + d] = models->info;
        continue;
      }
      condition.scaling_series.push_back(nullptr);
      auto trained = trained_by_key.at(keys[d]);
      condition.trained.push_back(trained);
      result.train[c * descriptor_count + d] = trained->info;
      const MatcherOptions& matcher_options = entries[d].matcher;
      const std::string matcher_key = keys[d] + NearestNeighbourKey(matcher_options).dump();
      auto& matcher = matcher_by_key[matcher_key];
      if (matcher == nullptr) {
        matcher = CreateMatcher(
            matcher_options, trained->database, entries[d].descriptor->default_distance(),
            DeriveSeed(options.seed, {"matcher", entries[d].label}), settings.threads);
      }
      condition.matchers.push_back(matcher);
      // Once per trained database and classifier options, like the matcher.
      auto [found, inserted] =
          classifier_by_key.try_emplace(keys[d] + WriteOptions(matcher_options).dump());
      TrainedClassifier& classifier = found->second;
      if (inserted && matcher_options.classifier != ClassifierType::kNearestNeighbour) {
        Timer timer;
        classifier.classifier = TrainClassifier(matcher_options, *trained->database);
        classifier.seconds = timer.ElapsedSeconds();
        Log(LogLevel::kInfo, "{}: {} trained on {} entries in {:.3f} s", entries[d].label,
            classifier.classifier->name(), trained->database->size(), classifier.seconds);
      }
      condition.classifiers.push_back(classifier.classifier);
      result.train[c * descriptor_count + d].classifier_seconds = classifier.seconds;
    }
  }

  // Per object, built once and shared by every trial thread.
  ObjectModels models;
  for (const ObjectModel& object : catalog.objects) {
    models.pose.emplace_back(object, static_cast<size_t>(options.pose.model_points),
                             DeriveSeed(options.seed, {"pose-model", object.id}));
    models.axes.push_back(PrincipalAxes(models.pose.back()));
    models.metric.emplace_back(
        SubsamplePoints(object.mesh.positions,
                        static_cast<size_t>(options.metrics.max_model_points)),
        object.symmetry);
  }
  // Distance fields from the base options: a sweep of pose.scaling_series keys changes the
  // search, not the fields (a larger swept initial epsilon reads the field's outside estimate).
  bool needs_fields = false;
  for (const ConditionState& condition : conditions) {
    needs_fields |= condition.experiment.options.pose.initial == InitialPoseMethod::kScalingSeries;
    for (const DescriptorEntry& entry : condition.experiment.descriptors)
      needs_fields |= entry.scaling_series != nullptr ||
                      entry.pose.initial == InitialPoseMethod::kScalingSeries;
    if (condition.experiment.options.pose.scaling_series.field_cell_mm !=
        options.pose.scaling_series.field_cell_mm)
      throw InputError(experiment.config_path +
                       ": sweep: expected pose.scaling_series.field_cell_mm to stay the same in "
                       "every condition (the distance fields are built once per run), found " +
                       ConditionLabel(options.sweep, condition.values));
  }
  if (needs_fields) {
    Timer timer;
    models.fields = BuildDistanceFields(models.pose, options.pose.scaling_series, settings.threads,
                                        experiment.config_path);
    Log(LogLevel::kInfo, "scaling series: distance fields of {} objects in {:.2f} s",
        models.fields.size(), timer.ElapsedSeconds());
  }

  if (journal) journal->Open();
  std::vector<size_t> to_run;
  for (size_t i : mine)
    if (!finished.count(static_cast<int64_t>(i))) to_run.push_back(i);
  std::vector<std::vector<TrialRow>> case_rows(plan.size());
  for (auto& [index, rows] : finished) case_rows[static_cast<size_t>(index)] = std::move(rows);

  if (!to_run.empty())
    Log(LogLevel::kInfo, "testing: {} test cases x {} descriptors on {} threads", to_run.size(),
        descriptor_count, result.threads);
  Progress progress("testing", mine.size(), settings.progress, mine.size() - to_run.size());
  std::atomic<size_t> next{0};
  ParallelFor(static_cast<size_t>(result.threads), result.threads, [&](size_t, int) {
    // Created on the first rendered view: whole-object observations need none.
    std::unique_ptr<Renderer> renderer;
    RenderedView clean, perturbed;
    Cloud cloud;
    for (size_t n = next.fetch_add(1); n < to_run.size(); n = next.fetch_add(1)) {
      const size_t index = to_run[n];
      const TestCase& test = plan[index];
      const ConditionState& condition = conditions[test.condition];
      const ExperimentOptions& condition_options = condition.experiment.options;
      if (test.scene) {
        TrialRow base;
        base.trial = static_cast<int64_t>(index);
        base.condition = condition.values;
        base.view = test.view;
        std::vector<TrialRow> rows = RunSceneCase(condition, catalog, models, test, base);
        if (journal) journal->Record(base.trial, rows);
        case_rows[index] = std::move(rows);
        progress.Advance();
        continue;
      }
      const ObjectModel& object = catalog.objects[test.object];
      const std::string view_name = std::to_string(test.view);

      TrialRow base;
      base.trial = static_cast<int64_t>(index);
      base.condition = condition.values;
      base.object = object.id;
      base.view = test.view;
      base.view_azimuth_deg = test.view_point.azimuth * kRadToDeg;
      base.view_elevation_deg = test.view_point.elevation * kRadToDeg;
      base.view_roll_deg = test.view_point.roll * kRadToDeg;
      base.view_distance_m = test.view_point.distance;

      if (condition_options.test.sampler == ViewSetOptions::Sampler::kSurface) {
        // Not rendered, perturbed (refused at load) or preprocessed: the sample is the input.
        Timer timer;
        SurfaceView surface = MakeSurfaceView(object, condition_options.test,
                                              condition_options.seed, "test", test.view);
        base.t_render_ms = timer.ElapsedMs();
        base.view_azimuth_deg = surface.view_point.azimuth * kRadToDeg;
        base.view_elevation_deg = surface.view_point.elevation * kRadToDeg;
        base.view_roll_deg = surface.view_point.roll * kRadToDeg;
        base.view_distance_m = surface.view_point.distance;
        Observation observation;
        observation.points = std::move(surface.points);
        observation.id = fmt::format("{}/test/{}", object.id, test.view);
        base.points = observation.points.size();
        std::vector<TrialRow> rows =
            RunDescriptors(condition, catalog, models, test, observation,
                           std::optional<Pose>(surface.cam_from_model), base);
        if (journal) journal->Record(base.trial, rows);
        case_rows[index] = std::move(rows);
        progress.Advance();
        continue;
      }
      if (renderer == nullptr) renderer = CreateOsmesaRenderer(options.camera, options.render);

      // Perturbation seeds name the object and view but not the condition: every condition of
      // a sweep draws the same random numbers (common random numbers), so the difference
      // between two columns is the swept parameter's effect, not a different noise sample.
      RenderSetup setup{CamFromModelForView(test.view_point), condition_options.lighting};
      PerturbationRecord record;
      Timer timer;
      Rng before = MakeRng(options.seed, {"perturb-before", object.id, view_name});
      condition.experiment.perturb->BeforeRender(&setup, &record, before);
      // Like the perturbations', the scene's draws do not name the condition: every condition
      // places the same distractors (where their views allow it).
      Rng scene_rng = MakeRng(options.seed, {"test-scene", object.id, view_name});
      ComposeTestView(*renderer, catalog.objects, test.object, setup.cam_from_model, setup.lighting,
                      condition_options.test_scene, scene_rng, &clean);
      clean.object_id = object.id;
      const RenderedView* view = &clean;
      if (!condition.experiment.perturb->empty()) {
        Rng after = MakeRng(options.seed, {"perturb-after", object.id, view_name});
        // A copy: the renderer clears only what it drew last, and noise reaches the background.
        condition.experiment.perturb->Apply(clean, &perturbed, &record, after);
        view = &perturbed;
      }
      base.t_render_ms = timer.ElapsedMs();
      timer.Restart();
      BackProject(*view, &cloud);
      Observation observation;
      observation.points =
          Preprocess(cloud, view->mask, view->intrinsics, condition_options.preprocess);
      observation.view = view;
      observation.id = fmt::format("{}/test/{}", object.id, test.view);
      base.points = observation.points.size();
      base.t_preprocess_ms = timer.ElapsedMs();
      if (!settings.views_folder.empty()) {
        WriteViewFiles(*view, setup.lighting,
                       fmt::format("{}/c{}/{}/test_{:04d}", settings.views_folder, test.condition,
                                   object.id, test.view));
      }
      std::vector<TrialRow> rows = RunDescriptors(condition, catalog, models, test, observation,
                                                  std::optional<Pose>(setup.cam_from_model), base,
                                                  RowKinds::kAll, true, renderer.get());
      if (journal) journal->Record(base.trial, rows);
      case_rows[index] = std::move(rows);
      progress.Advance();
    }
  });
  progress.Finish();

  for (size_t i : mine)
    for (TrialRow& row : case_rows[i]) result.rows.push_back(std::move(row));
  result.wall_seconds = wall.ElapsedSeconds();
  return result;
}

}  // namespace evalrun
