#pragma once

// `evalrun show RESULTS_DIR TRIAL`: re-creates exactly the view one trial of a finished run saw
// (same seeds, perturbations and scene, from the run's manifest.json), writes it as
// rgb/depth/mask/cloud/view.json, and draws each row's estimated pose (orange) beside the
// ground truth (green) over its colour image.

#include <string>
#include <vector>

namespace evalrun {

struct ShowResult {
  std::vector<std::string> files;  // what was written
  std::string summary;             // one line per row of the trial, for the terminal
};

// Throws InputError naming the folder or the trial when the run cannot be read, the trial is
// not in it, or it has no image (whole-object observations). Paths in the manifest are as the
// run saw them: run it from the folder the run was started in.
ShowResult ShowTrial(const std::string& results_folder, long long trial,
                     const std::string& out_folder);

}  // namespace evalrun
