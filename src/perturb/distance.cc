#include "perturb/distance.h"

#include "util/error.h"

namespace evalrun {

void Distance::BeforeRender(RenderSetup* setup, PerturbationRecord* record, Rng& rng) const {
  Eigen::Vector3d& t = setup->cam_from_model.translation;
  const double current = t.norm();
  // A camera at the model origin has no line to move along.
  EVALRUN_CHECK(current > 0, "distance: the camera sits at the model origin");
  const double target = options_.distance_m > 0 ? options_.distance_m : current * options_.scale;
  t *= target / current;
  record->Set("distance_m", target);
}

}  // namespace evalrun
