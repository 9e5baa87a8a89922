#pragma once

// Refinement from several initial poses (the Scaling Series' modes, the roll starts of a
// centroid pose): each is refined, and the posed model that explains the observation best wins.

#include <vector>

#include "geometry/pose.h"
#include "pose/pose_model.h"
#include "pose/refine.h"
#include "pose/verify.h"
#include "preprocess/point_set.h"

namespace evalrun {

struct BestRefinement {
  RefineResult refined;
  Verification verification;  // of `refined`, with the fit options
};

// Refines `observed` against `model` from every start and keeps the refinement with the
// highest inlier fraction under `fit` (ties and NaN fractions: the earlier start); no starts give
// a default (failed) refinement. Deterministic; the starts are tried in order.
BestRefinement RefineBestOf(const PointSet& observed, const PoseModel& model,
                            const std::vector<Pose>& starts, const RefineOptions& refine,
                            const VerifyOptions& fit);

}  // namespace evalrun
