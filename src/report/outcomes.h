#pragma once

// Each trial's right/wrong, kept in summary.json so paired tests need nothing but summaries:
// between the rows of a run ("pairwise"), and between a run and its baseline or another run.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stats/intervals.h"

namespace evalrun {

struct TrialOutcome {
  int64_t trial = 0;  // TrialRow::trial: the test case
  bool correct = false;
  bool pose_ok = false;
};

// {"trials": [[first, last], ...], "correct": hex, "pose_ok": hex} of outcomes in trial order:
// runs of consecutive trials, and one bit per trial, four to a hex digit, the first in the
// digit's highest bit.
nlohmann::json EncodeOutcomes(const std::vector<TrialOutcome>& outcomes);

// A summary row's "outcomes" back, nullopt when the row has none (summaries written before
// they existed). InputError naming `source` when they are malformed: ranges out of order or
// overlapping, more than 10^7 trials, hex of the wrong length or with other characters.
std::optional<std::vector<TrialOutcome>> DecodeOutcomes(const nlohmann::json& row,
                                                        const std::string& source);

// The 2 x 2 table of two sets of outcomes (each in trial order) on the trials both have.
PairedCounts PairOutcomes(const std::vector<TrialOutcome>& first,
                          const std::vector<TrialOutcome>& second, bool TrialOutcome::*field);

// How sure the change of a rate from one summary row to another (after - before) is:
// Newcombe's paired interval and McNemar's exact p when both rows hold outcomes of the same
// trials (a run against its baseline, same config and seed), else Newcombe's interval for
// independent rates from n_trials and n_correct / n_pose_ok (NaN bounds without them). The
// sources name the rows' files in errors.
struct RateChangeStats {
  Interval change;
  bool paired = false;
  double p = std::numeric_limits<double>::quiet_NaN();
};
RateChangeStats CompareRates(const nlohmann::json& before, const nlohmann::json& after,
                             bool recognition, double confidence, const std::string& before_source,
                             const std::string& after_source);

}  // namespace evalrun
