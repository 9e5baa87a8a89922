#pragma once

// The files of a run (DESIGN.md "Output of a run"): trials.csv, summary.json, summary.md,
// summary.tex, plots/*.svg and manifest.json, and the way back from trials.csv for merging
// shards.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runner/experiment.h"
#include "runner/results.h"

namespace evalrun {

// What the summary needs to know of the plan besides the rows.
struct SummaryPlan {
  std::string experiment;
  std::vector<SweepAxis> sweep;
  std::vector<std::string> descriptors;  // row order
  int top_k = 1;
  // [condition * descriptors + descriptor] in SweepConditions order; may be empty.
  std::vector<TrainInfo> train;
  // The intervals' coverage, the bootstrap's resamples and the seed they draw from
  // (report.confidence, report.bootstrap, the experiment seed).
  double confidence = 0.95;
  int bootstrap = 1000;
  uint64_t seed = 1;

  static SummaryPlan Of(const Experiment& experiment, const std::vector<TrainInfo>& train);
};

// trials.csv: one row per trial, sorted as given; a column per sweep axis (named by its key)
// between descriptor and object. Numbers are written shortest-round-trip, so ReadTrialsCsv
// gives back the same doubles; NaN is an empty cell; booleans 1/0.
std::string TrialsCsv(const std::vector<TrialRow>& rows, const std::vector<SweepAxis>& sweep);
// The rows of a trials.csv written by TrialsCsv for the same sweep; sweep cells are matched
// back to the axis values. Throws InputError naming the file, line and column when a cell or
// the header is not what TrialsCsv writes.
std::vector<TrialRow> ReadTrialsCsv(const std::string& path, const std::vector<SweepAxis>& sweep);

// summary.json: {"experiment", "sweep", "descriptors", "top_k", "statistics", "rows": [...],
// "pairwise": [...]}, one row per (condition, descriptor) in grid order; rows of conditions
// without trials (another shard's) are left out. Each row: descriptor, condition, n_trials,
// n_failed, n_rejected, recognition_rate, pose_success_rate, pose_success_rate_of_correct,
// top_k_rates, rot_err_deg / trans_err_mm {mean, median, rmse, p95, n}, add_mm / adds_mm {mean,
// median}, inlier_fraction {mean, median}, time_ms {render, preprocess, feature, match, pose:
// {mean, median, p95}}, train {views, failed_views, entries, seconds, from_cache}. NaN as null.
//
// How sure each number is ("statistics": {confidence, bootstrap, seed}): every rate R has
// R_ci = [low, high], its Wilson interval (top_k_rates_ci a list of them); the mean and median
// of errors and times have mean_ci and median_ci, percentile-bootstrap intervals seeded from
// the seed, the row and the value's name. A row's "outcomes" {"trials": [[first, last], ...],
// "correct": hex, "pose_ok": hex} holds each trial's right/wrong, in trial order, four trials
// per hex digit, the first in the digit's highest bit: what a paired test against another run
// needs. "pairwise" (two or more rows): per condition and rate (recognition_rate,
// pose_success_rate), every pair of rows compared on their shared trials: {"first", "second",
// "n", "both", "first_only", "second_only", "neither", "p" (exact McNemar), "p_holm" (Holm over
// the condition's pairs)}.
nlohmann::json MakeSummary(const SummaryPlan& plan, const std::vector<TrialRow>& rows);
// The summary a run of `plan` will have, before it ran: a row per condition and descriptor
// with the rates null, so a baseline can be held against it before any work.
nlohmann::json SummarySkeleton(const SummaryPlan& plan);

// The summary with the object as one more (last) sweep axis, "object": the per-object table
// of a run (`evalrun report --by-object`), e.g. a paper's per-object pose errors. Objects in
// the order they first appear in `rows`; each condition's training info is repeated per
// object.
nlohmann::json MakeSummaryByObject(const SummaryPlan& plan, std::vector<TrialRow> rows);

// Per pipeline and condition, which object each test case's true object was taken for:
// {"experiment", "sweep", "matrices": [{"descriptor", "condition", "objects": [true objects in
// order of first appearance, then objects only predicted], "counts": [[n per predicted object,
// then "none"] per true object, then a "none" row when a scene held none of the objects (its
// right answer is the "none" column)]}]}. A trial counts as a prediction when its status stands
// (ok, refine_failed); failed, rejected and not_found trials go to "none". The trials are
// MakeSummary's: scene detection rows (the scene's row is its answer) and scenes without ground
// truth are left out. For `evalrun report --confusion`.
nlohmann::json MakeConfusion(const SummaryPlan& plan, const std::vector<TrialRow>& rows);

// The plan back from a summary.json (merge reads it from the shards); train infos included.
SummaryPlan PlanFromSummary(const nlohmann::json& summary, const std::string& source);

// Scenes' per-cluster answers (TrialRow::detection), in the columns of trials.csv.
inline constexpr const char* kDetectionsFile = "detections.csv";

// Writes trials.csv (the trials), detections.csv (the detection rows, when there are any),
// summary.json, summary.md, summary.tex, (when `plots`) plots/*.svg and for a corruption-suite
// run its scores (WriteRobustnessFiles) into `folder`, each
// atomically. The caller writes manifest.json last.
void WriteRunFiles(const std::string& folder, const std::vector<TrialRow>& rows,
                   const std::vector<SweepAxis>& sweep, const nlohmann::json& summary, bool plots);

}  // namespace evalrun
