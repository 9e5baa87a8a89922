#pragma once

// The journal of a run (journal.jsonl in its results folder): a header line naming the run,
// then one line per finished test case with its rows. Lines are appended and flushed one at a
// time, so a kill loses at most the line being written, which a resume ignores; `--resume`
// continues from it and the result equals an uninterrupted run's.

#include <cstdint>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runner/results.h"

namespace evalrun {

class Journal {
 public:
  // Reads an existing journal at `path` into `finished` (test case -> rows), only with `resume`:
  // otherwise an existing journal is an InputError, so an unfinished run is never overwritten
  // by accident. The journal must name the same run: every key of `header` that `checked`
  // lists must be equal (an InputError otherwise). Nothing is written until Open.
  Journal(const std::string& path, const nlohmann::json& header,
          const std::vector<std::string>& checked, bool resume,
          std::map<int64_t, std::vector<TrialRow>>* finished);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // Starts writing (the header, unless the journal existed): called once training succeeded,
  // so a run refused before its first trial leaves no journal.
  void Open();
  // Appends one finished test case; thread-safe. Throws InputError when the disk refuses the
  // line (full, say): the lines before it stay.
  void Record(int64_t test_case, const std::vector<TrialRow>& rows);

 private:
  void Append(const std::string& line);
  void Read(const std::vector<std::string>& checked,
            std::map<int64_t, std::vector<TrialRow>>* finished);

  std::string path_;
  nlohmann::json header_;
  bool exists_ = false;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
  bool needs_newline_ = false;
};

}  // namespace evalrun
