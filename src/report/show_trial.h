#pragma once

// `evalrun show RESULTS_DIR TRIAL`: re-creates exactly the view one trial of a finished run saw
// (same seeds, perturbations and scene, from the run's manifest.json), writes it as
// rgb/depth/mask/cloud/view.json, and draws each row's estimated pose (orange) beside the
// ground truth (green) over its colour image. RunViews does the re-creating for the HTML
// report's gallery as well.

#include <memory>
#include <string>
#include <vector>

#include "report/pose_overlay.h"
#include "runner/results.h"

namespace evalrun {

struct PreparedCase;
struct RenderedView;
struct SweepAxis;

// A finished run's test cases, re-created on demand: the manifest, catalog and pose models are
// loaded once, each condition's plan made once. Paths in the manifest are as the run saw them:
// use it from the folder the run was started in. Not thread-safe (one renderer).
class RunViews {
 public:
  // InputError naming the folder when its manifest.json cannot be read.
  explicit RunViews(const std::string& results_folder);
  ~RunViews();
  RunViews(const RunViews&) = delete;
  RunViews& operator=(const RunViews&) = delete;

  // Trial `trial` prepared again (valid until the next call). InputError naming the folder and
  // the trial when the run has no such trial or it cannot be prepared.
  const PreparedCase& Prepare(long long trial);
  // What `row` of the prepared trial is drawn as: the truth (green) when known, then the
  // row's estimate (orange) labelled "row: predicted (status)".
  std::vector<OverlayPose> Poses(const TrialRow& row, const PreparedCase& prepared) const;
  const std::vector<SweepAxis>& sweep() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

struct ShowResult {
  std::vector<std::string> files;  // what was written
  std::string summary;             // one line per row of the trial, for the terminal
};

// Throws InputError naming the folder or the trial when the run cannot be read, the trial is
// not in it, or it has no image (whole-object observations).
ShowResult ShowTrial(const std::string& results_folder, long long trial,
                     const std::string& out_folder);

}  // namespace evalrun
