#include "pose/multi_start.h"

#include <utility>

namespace evalrun {

BestRefinement RefineBestOf(const PointSet& observed, const PoseModel& model,
                            const std::vector<Pose>& starts, const RefineOptions& refine,
                            const VerifyOptions& fit) {
  BestRefinement best;
  for (size_t s = 0; s < starts.size(); ++s) {
    RefineResult attempt = RefinePose(observed, model, starts[s], refine);
    const Verification verification = VerifyPose(observed, model, attempt.cam_from_model, fit);
    if (s == 0 || verification.inlier_fraction > best.verification.inlier_fraction) {
      best.refined = std::move(attempt);
      best.verification = verification;
    }
  }
  return best;
}

}  // namespace evalrun
