#include "report/outcomes.h"

#include <limits>

#include <fmt/format.h>

#include "stats/significance.h"
#include "util/error.h"

namespace evalrun {
namespace {

constexpr int64_t kMaxTrials = 10000000;  // a row; limits.max_trials bounds a whole run
constexpr int64_t kMaxTrialIndex = int64_t{1} << 50;

std::string Bits(const std::vector<TrialOutcome>& outcomes, bool TrialOutcome::*field) {
  std::string hex((outcomes.size() + 3) / 4, '0');
  for (size_t d = 0; d < hex.size(); ++d) {
    int digit = 0;
    for (size_t i = 4 * d; i < std::min(outcomes.size(), 4 * d + 4); ++i)
      if (outcomes[i].*field) digit |= 8 >> (i % 4);
    hex[d] = "0123456789abcdef"[digit];
  }
  return hex;
}

// A non-negative count of a row, or nullopt.
std::optional<size_t> Count(const nlohmann::json& row, const char* key) {
  const auto it = row.find(key);
  if (it == row.end() || !it->is_number_unsigned()) return std::nullopt;
  return it->get<size_t>();
}

bool SameTrials(const std::vector<TrialOutcome>& a, const std::vector<TrialOutcome>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].trial != b[i].trial) return false;
  return true;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

nlohmann::json EncodeOutcomes(const std::vector<TrialOutcome>& outcomes) {
  nlohmann::json ranges = nlohmann::json::array();
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (i == 0 || outcomes[i].trial != outcomes[i - 1].trial + 1)
      ranges.push_back({outcomes[i].trial, outcomes[i].trial});
    else
      ranges.back()[1] = outcomes[i].trial;
  }
  return {{"trials", ranges},
          {"correct", Bits(outcomes, &TrialOutcome::correct)},
          {"pose_ok", Bits(outcomes, &TrialOutcome::pose_ok)}};
}

std::optional<std::vector<TrialOutcome>> DecodeOutcomes(const nlohmann::json& row,
                                                        const std::string& source) {
  const auto found = row.find("outcomes");
  if (found == row.end()) return std::nullopt;
  const nlohmann::json& o = *found;
  const auto fail = [&](const std::string& what) {
    return InputError(fmt::format("{}: row {} {}: outcomes: expected {}", source,
                                  row.value("descriptor", "?"),
                                  row.value("condition", nlohmann::json::object()).dump(), what));
  };
  if (!o.is_object() || !o.contains("trials") || !o["trials"].is_array() ||
      !o.contains("correct") || !o["correct"].is_string() || !o.contains("pose_ok") ||
      !o["pose_ok"].is_string())
    throw fail("{\"trials\": [[first, last], ...], \"correct\": hex, \"pose_ok\": hex}");
  // The ranges first, then the bits' lengths, and only then the outcomes: a hostile file
  // cannot make us allocate more than its hex digits pay for.
  std::vector<std::pair<int64_t, int64_t>> ranges;
  int64_t count = 0, next = std::numeric_limits<int64_t>::min();
  for (const nlohmann::json& range : o["trials"]) {
    if (!range.is_array() || range.size() != 2 || !range[0].is_number_integer() ||
        !range[1].is_number_integer())
      throw fail("trials as [first, last] integer pairs");
    const int64_t first = range[0].get<int64_t>(), last = range[1].get<int64_t>();
    // Trials are plan indices: from 0, and far below where last - first + 1 could overflow.
    if (first < 0 || first < next || last < first || last >= kMaxTrialIndex ||
        last - first >= kMaxTrials || count + (last - first + 1) > kMaxTrials)
      throw fail("increasing, disjoint ranges of trials from 0, at most 10^7 trials in all");
    ranges.emplace_back(first, last);
    count += last - first + 1;
    next = last + 1;
  }
  const size_t digits = static_cast<size_t>((count + 3) / 4);
  for (const char* key : {"correct", "pose_ok"})
    if (o[key].get_ref<const std::string&>().size() != digits)
      throw fail(fmt::format("{} as {} hex digits (one per 4 trials), found {}", key, digits,
                             o[key].get_ref<const std::string&>().size()));
  std::vector<TrialOutcome> outcomes;
  outcomes.reserve(static_cast<size_t>(count));
  for (const auto& [first, last] : ranges)
    for (int64_t t = first; t <= last; ++t) outcomes.push_back({t, false, false});
  for (const auto& [key, field] : {std::pair{"correct", &TrialOutcome::correct},
                                   std::pair{"pose_ok", &TrialOutcome::pose_ok}}) {
    const std::string& hex = o[key].get_ref<const std::string&>();
    for (size_t i = 0; i < outcomes.size(); ++i) {
      const int digit = HexDigit(hex[i / 4]);
      if (digit < 0) throw fail(fmt::format("{} in lower-case hex digits", key));
      outcomes[i].*field = (digit & (8 >> (i % 4))) != 0;
    }
  }
  return outcomes;
}

PairedCounts PairOutcomes(const std::vector<TrialOutcome>& first,
                          const std::vector<TrialOutcome>& second, bool TrialOutcome::*field) {
  PairedCounts counts;
  for (size_t i = 0, j = 0; i < first.size() && j < second.size();) {
    if (first[i].trial < second[j].trial) {
      ++i;
    } else if (second[j].trial < first[i].trial) {
      ++j;
    } else {
      const bool a = first[i].*field, b = second[j].*field;
      ++(a && b ? counts.both : a ? counts.first_only : b ? counts.second_only : counts.neither);
      ++i;
      ++j;
    }
  }
  return counts;
}

RateChangeStats CompareRates(const nlohmann::json& before, const nlohmann::json& after,
                             bool recognition, double confidence, const std::string& before_source,
                             const std::string& after_source) {
  RateChangeStats stats;
  const auto first = DecodeOutcomes(before, before_source);
  const auto second = DecodeOutcomes(after, after_source);
  if (first && second && !first->empty() && SameTrials(*first, *second)) {
    const PairedCounts counts = PairOutcomes(
        *first, *second, recognition ? &TrialOutcome::correct : &TrialOutcome::pose_ok);
    stats.paired = true;
    stats.p = McNemarExactP(counts.first_only, counts.second_only);
    stats.change = NewcombePairedDifference(counts, confidence);
    return stats;
  }
  const char* successes = recognition ? "n_correct" : "n_pose_ok";
  const auto n0 = Count(before, "n_trials"), k0 = Count(before, successes);
  const auto n1 = Count(after, "n_trials"), k1 = Count(after, successes);
  if (n0 && k0 && n1 && k1 && *k0 <= *n0 && *k1 <= *n1)
    stats.change = NewcombeDifference(*k0, *n0, *k1, *n1, confidence);
  return stats;
}

}  // namespace evalrun
