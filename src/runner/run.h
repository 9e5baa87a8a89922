#pragma once

#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "runner/experiment.h"
#include "runner/results.h"

namespace evalrun {

struct RunSettings {
  int threads = 0;  // 0: all cores
  bool progress = true;
  std::string out_folder;    // holds the journal (journal.jsonl)
  std::string cache_folder;  // training databases; empty: no cache
  bool resume = false;       // continue the journal in out_folder
  int shard_index = 0;       // this run's 0-based shard ...
  int shard_count = 1;       // ... of this many
  std::string views_folder;  // non-empty: write every test view's files under it
};

struct RunResult {
  std::vector<TrialRow> rows;  // sorted by (trial, descriptor order): identical for any threads
  // [condition * descriptors + descriptor]; default (zero views) for conditions not trained
  // because this shard has none of their trials.
  std::vector<TrainInfo> train;
  size_t test_cases = 0;          // (condition, object, view) triples in this shard
  size_t test_cases_resumed = 0;  // of which the journal already held
  size_t test_cases_total = 0;    // in the whole plan (all shards)
  std::string inputs_hash;        // InputsHash: what the journal checked
  int threads = 1;
  double wall_seconds = 0;
};

// The journal's name in the output folder. It exists only while a run is unfinished (the
// caller removes it after writing the results).
inline constexpr const char* kJournalFile = "journal.jsonl";

// A hash of what the run reads besides its config: every object's content (mesh, texture,
// scale, symmetry: ObjectModel::content_hash) and every scene file's bytes. The journal holds
// it, so a resume after an edited mesh or capture is refused instead of mixing old and new
// trials; manifest.json records it.
std::string InputsHash(const Experiment& experiment, const Catalog& catalog);

// Runs the experiment: trains (or loads from the cache) every descriptor, then runs every
// trial of this shard — each (condition, object, test view) is rendered, perturbed and
// preprocessed once and then described, matched, posed and scored by every descriptor —
// journaling each finished test case so a killed run can resume. A trial that fails is a row
// with its status and message. Throws InputError for bad input (including a journal of
// another experiment).
RunResult RunExperiment(const Experiment& experiment, const Catalog& catalog,
                        const RunSettings& settings);

}  // namespace evalrun
