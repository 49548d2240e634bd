// Tests for controllers/formation/thruster_fault.hpp: Eq. 1.3 and the §2.3.2 scenarios (spec ch2 check 7).
#include "controllers/formation/thruster_fault.hpp"

#include <gtest/gtest.h>

namespace hilstation::controllers {
namespace {

TEST(ThrusterFault, LossOfEffectivenessScalesEveryAxisFromItsStart) {
  ThrusterFaultModel model(loss_of_effectiveness_on_all_axes(0.1, 113.5));
  const Eigen::Vector3d u(0.01, -0.004, 0.002);
  EXPECT_EQ(model.apply(113.4, u), u);
  EXPECT_LT((model.apply(113.5, u) - 0.1 * u).norm(), 1e-18);
  EXPECT_LT((model.apply(1e6, u) - 0.1 * u).norm(), 1e-18);
}

TEST(ThrusterFault, LockInPlaceHoldsTheCommandOfItsFirstSampleUntilItEnds) {
  ThrusterFaultModel model(faults_on_all_axes(ThrusterFaultKind::LockInPlace, 10.0, 20.0));
  const Eigen::Vector3d at_onset(0.003, -0.01, 0.0);
  EXPECT_EQ(model.apply(10.0, at_onset), at_onset);
  EXPECT_EQ(model.apply(15.0, Eigen::Vector3d(-0.01, 0.01, 0.005)), at_onset);
  const Eigen::Vector3d after(0.001, 0.002, 0.003);
  EXPECT_EQ(model.apply(20.0, after), after);
}

TEST(ThrusterFault, FloatGivesZeroThrustOnlyInsideItsWindowAndOnlyOnItsAxis) {
  ThrusterFaultModel model({ThrusterFault{ThrusterFaultKind::Float, 1, 1.0, 5.0, 8.0}});
  const Eigen::Vector3d u(0.01, 0.01, -0.01);
  EXPECT_EQ(model.apply(4.9, u), u);
  EXPECT_EQ(model.apply(5.0, u), Eigen::Vector3d(0.01, 0.0, -0.01));
  EXPECT_EQ(model.apply(8.0, u), u);
}

}  // namespace
}  // namespace hilstation::controllers
