#pragma once

#include <string>
#include <vector>

#include "runner/results.h"

namespace evalrun {

// The scene's trial row of one pipeline from its per-cluster rows (`cluster_rows[k]` describes
// cluster k; each has its own status, prediction, pose and inlier fraction):
//  - with a ground-truth object: the clusters the pipeline recognised as that object and did
//    not reject; the one with the highest inlier fraction (then the larger cluster) is its
//    answer. It is correct when it is the object's cluster (`truth_cluster`; any cluster when
//    that is unknown, -1). None: status "not_found", or "rejected" when verification withdrew
//    every such recognition; the rank is the object's in its own cluster's ranking. When every
//    cluster failed for one reason (a scene without colour for a colour descriptor), the row
//    fails with it.
//  - without one: the best verified detection of any object, status "unscored".
//  - "none" (kNoObjectInScene, a scene without the dataset's objects): that detection is a
//    false positive; without one the row is right ("not here", ScoreAbsence).
// `scene_row` holds the scene's columns (trial, condition, view ...); the result keeps them and
// takes the chosen cluster's answer. Pure.
TrialRow SelectSceneRow(const std::vector<TrialRow>& cluster_rows, const std::string& scene_object,
                        int truth_cluster, const TrialRow& scene_row);

}  // namespace evalrun
