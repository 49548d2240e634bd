#include "daemon/core/fault_spec.hpp"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

namespace hilstation::daemon {
namespace {

using ::testing::HasSubstr;

std::string error_of(std::string_view spec) {
  try {
    (void)parse_fault_spec(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(FaultSpec, ParsesTheIssueExamples) {
  const auto bias = parse_fault_spec("wheel1:bias=0.1@10-30");
  EXPECT_EQ(bias.target, FaultTarget::Wheel);
  EXPECT_EQ(bias.channel, 1);
  EXPECT_EQ(bias.kind, FaultKind::Bias);
  EXPECT_DOUBLE_EQ(bias.value, 0.1);
  EXPECT_DOUBLE_EQ(bias.start_s, 10.0);
  EXPECT_EQ(bias.end_s, 30.0);

  const auto scale = parse_fault_spec("wheel2:scale=0.5@10");
  EXPECT_EQ(scale.kind, FaultKind::Scale);
  EXPECT_FALSE(scale.end_s.has_value());

  EXPECT_EQ(parse_fault_spec("wheel3:fail@10").kind, FaultKind::Fail);
  EXPECT_EQ(parse_fault_spec("wheel4:stuck@12").kind, FaultKind::Stuck);
  EXPECT_EQ(parse_fault_spec("link:loss=0.05@0-60").kind, FaultKind::Loss);
  EXPECT_EQ(parse_fault_spec("link:drop@20-22").kind, FaultKind::Drop);
  EXPECT_EQ(parse_fault_spec("board:silent@30").target, FaultTarget::Board);
  EXPECT_EQ(parse_fault_spec("valve3:stuck@5").channel, 3);
  EXPECT_EQ(parse_fault_spec("camera:drop@20-21").target, FaultTarget::Camera);
}

TEST(FaultSpec, IsActiveFromStartUntilBeforeEnd) {
  const auto f = parse_fault_spec("link:drop@20-22");
  EXPECT_FALSE(f.active_at(19.999));
  EXPECT_TRUE(f.active_at(20.0));
  EXPECT_TRUE(f.active_at(21.9));
  EXPECT_FALSE(f.active_at(22.0));
  EXPECT_TRUE(parse_fault_spec("wheel3:fail@10").active_at(1e6));
}

TEST(FaultSpec, RejectsMalformedSpecsWithPreciseMessages) {
  EXPECT_THAT(error_of("wheel5:fail@1"), HasSubstr("wheel number must be 1..4"));
  EXPECT_THAT(error_of("wheel1:melt@1"), HasSubstr("unknown kind \"melt\""));
  EXPECT_THAT(error_of("wheel1:melt@1"), HasSubstr("allowed: bias, scale, fail, short, stuck"));
  EXPECT_THAT(error_of("wheel1:bias@1"), HasSubstr("needs =VALUE"));
  EXPECT_THAT(error_of("wheel1:fail=2@1"), HasSubstr("takes no value"));
  EXPECT_THAT(error_of("wheel1:scale=1.5@1"), HasSubstr("value must be in [0"));
  EXPECT_THAT(error_of("wheel1:bias=0.1"), HasSubstr("missing '@START'"));
  EXPECT_THAT(error_of("wheel1:bias=abc@1"), HasSubstr("\"abc\" is not a number"));
  EXPECT_THAT(error_of("wheel1:fail@30-10"), HasSubstr("end time must be after start"));
  EXPECT_THAT(error_of("rudder1:fail@1"), HasSubstr("unknown target"));
  EXPECT_THAT(error_of("link"), HasSubstr("missing ':'"));
  EXPECT_THAT(error_of("board:silent@-1"), HasSubstr("start time must be >= 0"));
}

// The formation thruster faults of thesis §2.3.2 (F1 loss of effectiveness, F2 lock in place,
// F3 float), one thruster per LVLH axis.
TEST(FaultSpec, ParsesTheFormationThrusterFaults) {
  const auto loe = parse_fault_spec("thruster1:scale=0.1@113.54");
  EXPECT_EQ(loe.target, FaultTarget::Thruster);
  EXPECT_EQ(loe.channel, 1);
  EXPECT_EQ(loe.kind, FaultKind::Scale);
  EXPECT_DOUBLE_EQ(loe.value, 0.1);
  EXPECT_DOUBLE_EQ(loe.start_s, 113.54);
  const auto lock = parse_fault_spec("thruster2:stuck@5676.81-12488.99");
  EXPECT_EQ(lock.kind, FaultKind::Stuck);
  EXPECT_EQ(lock.end_s, 12488.99);
  EXPECT_EQ(parse_fault_spec("thruster3:float@2838.41-8515.22").kind, FaultKind::Float);
  EXPECT_THAT(error_of("thruster4:float@1"), HasSubstr("thruster number must be 1..3"));
  EXPECT_THAT(error_of("thruster1:fail@1"), HasSubstr("allowed: scale, stuck, float"));
  EXPECT_THAT(error_of("thruster1:scale=2@1"), HasSubstr("value must be in [0"));
  EXPECT_THAT(error_of("wheel1:float@1"), HasSubstr("unknown kind \"float\""));
}

}  // namespace
}  // namespace hilstation::daemon

namespace hilstation::daemon {
namespace {

TEST(FaultSpec, CameraFaultsSayWhichFramesAreDroppedAndWhichLedIsOff) {
  const auto faults = parse_fault_specs({"led2:fail@5-6", "led3:fail@5.5", "camera:drop@10-11",
                                         "valve1:fail@0"});
  EXPECT_EQ(faults[0].target, FaultTarget::Led);
  EXPECT_EQ(faults[0].channel, 2);
  EXPECT_FALSE(camera_faults_at(faults, 4.9).led_off.has_value());
  EXPECT_EQ(camera_faults_at(faults, 5.0).led_off, 1U);  // 0-based
  EXPECT_EQ(camera_faults_at(faults, 5.7).led_off, 1U);  // the first listed wins
  EXPECT_EQ(camera_faults_at(faults, 6.0).led_off, 2U);
  EXPECT_FALSE(camera_faults_at(faults, 9.9).dropped);
  EXPECT_TRUE(camera_faults_at(faults, 10.0).dropped);
  EXPECT_FALSE(camera_faults_at(faults, 11.0).dropped);
  EXPECT_THROW((void)parse_fault_spec("led7:fail@1"), std::invalid_argument);
  EXPECT_THROW((void)parse_fault_spec("led1:stuck@1"), std::invalid_argument);
}

}  // namespace
}  // namespace hilstation::daemon
