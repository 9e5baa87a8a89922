#include "metrics/recognition.h"

#include <string_view>
#include <unordered_set>

#include "util/error.h"

namespace evalrun {

int RankOfTruth(const std::vector<std::string>& ranked_objects, const std::string& true_object) {
  std::unordered_set<std::string_view> seen;
  for (const std::string& id : ranked_objects) {
    if (!seen.insert(id).second) continue;  // a repeat keeps its first place
    if (id == true_object) return static_cast<int>(seen.size());
  }
  return 0;
}

bool TopKCorrect(const std::vector<std::string>& ranked_objects, const std::string& true_object,
                 int k) {
  EVALRUN_CHECK(k >= 1, "top-k needs k >= 1");
  const int rank = RankOfTruth(ranked_objects, true_object);
  return rank >= 1 && rank <= k;
}

bool Top1Correct(const std::vector<std::string>& ranked_objects, const std::string& true_object) {
  return !ranked_objects.empty() && ranked_objects.front() == true_object;
}

}  // namespace evalrun
