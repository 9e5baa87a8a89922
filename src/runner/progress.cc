#include "runner/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include <fmt/format.h>

namespace evalrun {
namespace {

std::string FormatDuration(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02d}", s / 60, s % 60);
}

}  // namespace

Progress::Progress(std::string what, size_t total, bool enabled, size_t already_done)
    : what_(std::move(what)),
      total_(total),
      already_done_(already_done),
      enabled_(enabled && total > 0),
      terminal_(::isatty(STDERR_FILENO) == 1),
      done_(already_done) {}

Progress::~Progress() { Finish(); }

void Progress::Advance(size_t count) {
  const size_t done = done_.fetch_add(count) + count;
  if (!enabled_) return;
  // Terminals get a live bar; logs a line every 10 s, which keeps a day-long run's log short.
  const double interval = terminal_ ? 0.2 : 10.0;
  const double now = wall_.ElapsedSeconds();
  if (now < next_print_s_.load(std::memory_order_relaxed)) return;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || now < next_print_s_.load() || finished_) return;
  next_print_s_.store(now + interval);
  Print(done, false);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) Print(done_.load(), true);
}

void Progress::Print(size_t done, bool final) {
  const double seconds = wall_.ElapsedSeconds();
  const double rate = (done - std::min(done, already_done_)) / std::max(seconds, 1e-9);
  const double eta = rate > 0 ? (total_ - std::min(done, total_)) / rate : -1;
  const std::string numbers =
      final ? fmt::format("{}/{} in {} ({:.1f}/s)", done, total_, FormatDuration(seconds), rate)
            : fmt::format("{}/{} ({:.1f}/s, ETA {})", done, total_, rate, FormatDuration(eta));
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * std::min(1.0, double(done) / total_));
    std::fprintf(stderr, "\r%s [%s%s] %s\033[K%s", what_.c_str(), std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), numbers.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s: %s\n", what_.c_str(), numbers.c_str());
  }
  std::fflush(stderr);
}

}  // namespace evalrun
