#include "robohop/simulation/bumper_reflex.h"

#include <gtest/gtest.h>

namespace robohop::simulation {
namespace {

TEST(BumperReflex, PassesCommandsThroughUntilABump) {
  BumperReflex reflex;
  double v = 0.3, omega = -0.2;
  reflex.Apply(false, 1.5, &v, &omega);
  EXPECT_EQ(v, 0.3);
  EXPECT_EQ(omega, -0.2);
  EXPECT_FALSE(reflex.recovering());
}

TEST(BumperReflex, TurnsTheWayTheCommandTurnedThenDrivesStraight) {
  BumperReflex reflex;
  std::vector<std::pair<double, double>> out;
  for (int step = 0; step < 8; ++step) {
    double v = 0.3, omega = -0.2;
    reflex.Apply(step == 0, 1.5, &v, &omega);
    out.emplace_back(v, omega);
  }
  for (int i = 0; i < BumperReflex::kTurnSteps; ++i) {
    EXPECT_EQ(out[i].first, 0.0) << i;
    EXPECT_EQ(out[i].second, -1.5) << i;  // right, as the command turned
  }
  for (int i = BumperReflex::kTurnSteps; i < 6; ++i) {
    EXPECT_EQ(out[i].first, 0.3) << i;
    EXPECT_EQ(out[i].second, 0.0) << i;
  }
  EXPECT_EQ(out[6].second, -0.2);  // recovered: the command again
}

TEST(BumperReflex, ABumpWhileRecoveringKeepsTheTurnDirectionAndResetForgets) {
  BumperReflex reflex;
  double v = 0.3, omega = 0.4;
  reflex.Apply(true, 1.5, &v, &omega);
  EXPECT_EQ(omega, 1.5);
  v = 0.3, omega = -0.4;  // the command now turns right, but the recovery goes on left
  reflex.Apply(true, 1.5, &v, &omega);
  EXPECT_EQ(omega, 1.5);
  reflex.Reset();
  v = 0.3, omega = -0.4;
  reflex.Apply(false, 1.5, &v, &omega);
  EXPECT_EQ(omega, -0.4);
}

}  // namespace
}  // namespace robohop::simulation
