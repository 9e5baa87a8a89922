#pragma once

#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "runner/experiment.h"
#include "runner/results.h"

namespace evalrun {

// The pose estimates of a run in the BOP Challenge results format (report/bop.h), one file per
// pipeline row, bop/evalrun-<row>_<experiment>-test.csv, so that bop_toolkit can score them.
// Every trial row with an estimated pose and an accepted answer (ok, refine_failed, unscored)
// is one estimate: scene_id the sweep condition, im_id the test case (a scene: its file
// index), obj_id the predicted object's BOP id (bop_obj_id in the manifest, else its 1-based
// place in the dataset), score the verification inlier fraction (1 when not computed), time
// the row's feature + match + pose time in seconds. Returns the files written.
std::vector<std::string> WriteBopResults(const std::string& folder, const Experiment& experiment,
                                         const Catalog& catalog, const std::vector<TrialRow>& rows);

}  // namespace evalrun
