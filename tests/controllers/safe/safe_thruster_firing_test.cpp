// Tests for controllers/safe/safe_thruster_firing.hpp: the §10.6 firing table and the interlock
// (AC-27), every input enumerated.
#include "controllers/safe/safe_thruster_firing.hpp"

#include <gtest/gtest.h>

namespace hilstation::controllers {
namespace {

using sim::SafeThruster;
using sim::ValveMask;

ValveMask mask_of(std::initializer_list<SafeThruster> thrusters) {
  ValveMask mask;
  for (SafeThruster t : thrusters) mask.set(sim::index(t));
  return mask;
}

const ValveMask kL = mask_of({SafeThruster::Lt, SafeThruster::Lb});
const ValveMask kR = mask_of({SafeThruster::Rt, SafeThruster::Rb});
const ValveMask kB = mask_of({SafeThruster::Bl, SafeThruster::Br});
const ValveMask kT = mask_of({SafeThruster::Tl, SafeThruster::Tr});

bool opposing_open(const ValveMask& m) {
  return ((m & kL).any() && (m & kR).any()) || ((m & kB).any() && (m & kT).any());
}

TEST(SafeThrusterFiring, FiringTableMatchesSection10_6ForAllNineSignPairsAC27) {
  using D = ThrustDirection;
  const struct {
    D x, y;
    ValveMask expected;
  } table[] = {{D::positive, D::off, kL},           {D::negative, D::off, kR},
               {D::off, D::positive, kB},           {D::off, D::negative, kT},
               {D::off, D::off, ValveMask{}},       {D::positive, D::positive, kL | kB},
               {D::positive, D::negative, kL | kT}, {D::negative, D::positive, kR | kB},
               {D::negative, D::negative, kR | kT}};
  for (const auto& row : table) {
    const ValveMask fired = fire_thrusters(row.x, row.y);
    EXPECT_EQ(fired, row.expected);
    EXPECT_FALSE(opposing_open(fired));
    EXPECT_EQ(interlock(fired), fired);  // a table entry never trips the interlock
  }
}

TEST(SafeThrusterFiring, InterlockNeverLetsOpposingThrustersOpenForAnyOf256MasksAC27) {
  for (unsigned bits = 0; bits < 256; ++bits) {
    const ValveMask in(bits);
    const ValveMask out = interlock(in);
    EXPECT_FALSE(opposing_open(out)) << in;
    EXPECT_EQ(out & ~in, ValveMask{}) << in;  // never opens what was not commanded
    if (!opposing_open(in)) {
      EXPECT_EQ(out, in) << in;
    }
    // A conflicting axis is closed whole; the other axis is untouched.
    if ((in & kL).any() && (in & kR).any()) {
      EXPECT_EQ(out & (kL | kR), ValveMask{}) << in;
    }
    if (!((in & kB).any() && (in & kT).any())) {
      EXPECT_EQ(out & (kB | kT), in & (kB | kT)) << in;
    }
  }
}

TEST(SafeThrusterFiring, InvalidCommandClosesEveryValve) {
  SafeForceCommand cmd;
  cmd.valid = false;
  cmd.x = ThrustDirection::positive;
  EXPECT_EQ(valve_command(cmd), ValveMask{});
  cmd.valid = true;
  EXPECT_EQ(valve_command(cmd), kL);
}

TEST(SafeThrusterFiring, UnderactuatedLawOnlyEverOpensTheYGroup) {
  const SafeSmcGains g;
  for (double x = -0.2; x <= 0.2; x += 0.05) {
    for (double v = -0.05; v <= 0.05; v += 0.01) {
      const SafeForceCommand cmd =
          safe_underactuated_law(SafeBodyError{x, -x, v, -v}, SafeSpin{0.0033, 0.0}, g);
      EXPECT_EQ(valve_command(cmd) & (kL | kR), ValveMask{});
    }
  }
}

}  // namespace
}  // namespace hilstation::controllers
