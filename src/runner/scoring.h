#pragma once

// Every pipeline's outcome is scored here, the same way: the metrics are applied once,
// outside the pipelines, against the test case's ground truth.

#include <string>

#include "dataset/catalog.h"
#include "metrics/score.h"
#include "runner/pipeline.h"
#include "runner/results.h"
#include "runner/test_source.h"

namespace evalrun {

// The trial row of `outcome`: `row` (the test case's columns and the row's label) with what
// the pipeline found. Outcomes that stand (ok, refine_failed) are scored against `truth`: the
// rank of the true object, and with a true pose the pose errors and success (`thresholds`); a
// true object without a pose scores the recognition alone, no true object nothing. Failed and
// rejected outcomes keep what they found, unscored. In a scene without the dataset's objects
// (truth.absent) a standing outcome is a false positive and a rejected or not_found one the
// right answer (ScoreAbsence). `view` is the image the pipeline saw (its camera gives MSPD;
// null for whole-object observations).
TrialRow ScoreOutcome(TrialRow row, const TrialOutcome& outcome, const GroundTruth& truth,
                      const RenderedView* view, const Catalog& catalog, const ObjectModels& models,
                      const SuccessThresholds& thresholds);

// Scores a row of a scene that holds none of the dataset's objects (scenes.files[].object
// "none"), where "not here" is the right answer. `detected`: a detection stands (the row's
// predicted_object, at its cluster and pose). Then the row is a false positive: wrong, pose
// failed, and scored (an unscored scene answer becomes ok). Otherwise it is right: correct, rank 1
// and pose_ok (there is no pose to get wrong), status not_found, what the pipeline said kept in the
// message. Pure.
TrialRow ScoreAbsence(TrialRow row, bool detected);

}  // namespace evalrun
