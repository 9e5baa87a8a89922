#pragma once

#include <string>
#include <vector>

namespace evalrun {

// Recognition from a ranked list of predicted object ids, best first. The list may repeat ids
// (the top views of a nearest-neighbour search often show the same object); repeats count once,
// at their first place, so "top-k" means "among the first k distinct objects".

// 1-based rank of `true_object` among the distinct ids of `ranked_objects`; 0 when absent.
int RankOfTruth(const std::vector<std::string>& ranked_objects, const std::string& true_object);

// Top-k recognition (k >= 1): the true object is among the first k distinct predictions.
// Higher is better when averaged into a rate.
bool TopKCorrect(const std::vector<std::string>& ranked_objects, const std::string& true_object,
                 int k);

// Top-1 recognition: the best-ranked prediction is the true object.
bool Top1Correct(const std::vector<std::string>& ranked_objects, const std::string& true_object);

}  // namespace evalrun
