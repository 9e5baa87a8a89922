#pragma once

#include <string>
#include <vector>

#include "dataset/catalog.h"
#include "runner/experiment.h"
#include "runner/results.h"

namespace evalrun {

// For a run on scenes with scenes.pictures on: per scene and pipeline row,
// pictures/scene<file>_c<condition>_<row>.png, the scene's image with the row's answer (the
// predicted object posed at its estimate, orange, labelled with row, object and status) and the
// ground truth (green) when the scene gives one. Scenes are read again from their files (a
// scene that cannot be read is skipped: its rows already say why). Returns the pictures
// written.
std::vector<std::string> WriteScenePictures(const std::string& folder, const Experiment& experiment,
                                            const Catalog& catalog,
                                            const std::vector<TrialRow>& rows);

}  // namespace evalrun
