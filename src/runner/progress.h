#pragma once

#include <atomic>
#include <cstddef>
#include <mutex>
#include <string>

#include "util/timer.h"

namespace evalrun {

// Progress of a long loop on stderr: a bar redrawn in place with rate and ETA when stderr is
// a terminal, a plain line every few seconds otherwise (CI logs, nohup); nothing when
// disabled. Advance is thread-safe and cheap (one atomic add; it prints at most 5 times a
// second).
class Progress {
 public:
  // `already_done` of `total` were finished before (a resumed run): they count towards the
  // bar, not towards the rate.
  Progress(std::string what, size_t total, bool enabled, size_t already_done = 0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(size_t count = 1);
  // Prints the final state (once); the destructor calls it.
  void Finish();

 private:
  void Print(size_t done, bool final);

  std::string what_;
  size_t total_;
  size_t already_done_;
  bool enabled_;
  bool terminal_;
  std::atomic<size_t> done_;
  std::mutex mutex_;
  Timer wall_;
  std::atomic<double> next_print_s_{0};  // on wall_'s clock (never restarted: safe to read)
  bool finished_ = false;
};

}  // namespace evalrun
