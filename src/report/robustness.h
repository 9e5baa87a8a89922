#pragma once

// The corruption suite's scores (docs/corruptions.md): per pipeline and corruption the
// corruption error relative to a reference pipeline, in the form of ImageNet-C (Hendrycks &
// Dietterich 2019) and ModelNet-C (Ren et al. 2022). From summary.json, which every run, merge
// and Slurm job writes from trials.csv, so shards give the same scores.

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "report/table.h"

namespace evalrun {

inline constexpr const char* kCorruptionNameKey = "perturb.corruption.name";
inline constexpr const char* kCorruptionSeverityKey = "perturb.corruption.severity";

// True when the summary's sweep has a perturb.corruption.name and a .severity axis.
bool IsCorruptionSuite(const nlohmann::json& summary);

// The scores, as JSON:
//   {"experiment", "reference", "descriptors" (the summary's row order), "corruptions": [{"name",
//   "group"}], "severities": [1, ...],
//    "metrics": [{"metric": "recognition_rate", "title", "rows": [{"descriptor",
//      "clean_error", "mean_error", "mce", "rmce", "n_ce", "n_rce",
//      "groups": {group: mCE over its corruptions},
//      "corruptions": {name: {"errors": [E per severity], "ce", "rce"}}}]}]}
// for recognition_rate and pose_success_rate, and bop.ar_mssd (the BOP average recall of MSSD)
// where every row has one. Every value is a fraction (null when undefined):
//   E_{s,c}   error, 1 - rate (1 - AR), of corruption c at severity s;
//   clean     error of the "clean" rows (mean over their severities: the same views);
//   CE_c    = sum_s E_{s,c} / sum_s E^ref_{s,c}                      (null: reference sum 0);
//   RCE_c   = sum_s (E_{s,c} - E_clean) / sum_s (E^ref_{s,c} - E^ref_clean)
//                                        (null: the reference does not lose by the corruption);
//   mCE, RmCE the means of the defined CE_c, RCE_c (n_ce, n_rce of them); mean_error the mean
//   of every E_{s,c}. Lower is better in all; CE 1 is the reference's error.
// Rows are sorted by mCE (ties in the summary's order). Throws InputError naming `source` when
// the summary is not a whole corruption-suite run (a shard's, an axis of names or severities
// that repeats a value, a severity outside 0..5, no clean condition, no corruption at a severity
// of 1 or more), the reference is not one of its rows, or a condition has no rate.
nlohmann::json MakeRobustness(const nlohmann::json& summary, const std::string& reference,
                              const std::string& source);

// The leaderboard per metric (rank, pipeline, clean error, mean error, mCE, RmCE, mCE per group;
// best bold) and the CE of every corruption (corruptions as rows, pipelines as columns), in
// percent. CSV is one long form: metric, descriptor, corruption ("all" for the means), group,
// clean_error, mean_error, ce, rce, as fractions.
std::string RobustnessTables(const nlohmann::json& robustness, TableFormat format);

// One SVG per metric and corruption group: the group's mean error against severity (0: clean),
// one line per pipeline; {file name, svg}, "robustness_<metric>_<group>.svg".
std::vector<std::pair<std::string, std::string>> RobustnessPlots(const nlohmann::json& robustness);

// The reference a run scores against unless told otherwise: ESF (the classic PCL baseline) when
// the run has an "esf" row, else its first row.
std::string DefaultReference(const nlohmann::json& summary);

// For a corruption-suite summary: robustness.md, robustness.tex, robustness.csv and (when
// `plots`) plots/robustness_*.svg in `folder`, against DefaultReference; returns false and
// writes nothing when the summary is not a suite's, is a shard's ("shard" other than "1/1") or
// cannot be scored.
bool WriteRobustnessFiles(const std::string& folder, const nlohmann::json& summary, bool plots);

}  // namespace evalrun
