#include "robohop/simulation/bumper_reflex.h"

namespace robohop::simulation {

void BumperReflex::Apply(bool collided, double max_omega, double* v, double* omega) {
  if (collided) {  // (again while recovering: turn further the same way)
    if (recovery_ == 0) sign_ = *omega >= 0 ? 1 : -1;  // the way the command turned
    recovery_ = kTurnSteps + kStraightSteps;
  }
  if (recovery_ > 0) {
    *v = recovery_ > kStraightSteps ? 0.0 : *v;
    *omega = recovery_ > kStraightSteps ? sign_ * max_omega : 0.0;
    --recovery_;
  }
}

}  // namespace robohop::simulation
