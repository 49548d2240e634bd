// The daemon's control thread calls SpacecraftModel::derivatives() and step() on the hot path:
// they must not allocate. Counts malloc calls around them (test binary only, glibc).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>

#include "sim/attitude/spacecraft.hpp"

namespace {
std::atomic<long> g_malloc_calls{0};  // test-only instrumentation
}  // namespace

// Eigen allocates through std::malloc (and operator new ends there too), so interpose malloc
// for this test binary (glibc: forward to __libc_malloc). AddressSanitizer owns malloc itself
// (memory from __libc_malloc would reach its free()), so the sanitizer build skips the count.
#if defined(__SANITIZE_ADDRESS__)
#define HILSTATION_COUNTS_MALLOC 0
#else
#define HILSTATION_COUNTS_MALLOC 1
extern "C" void* __libc_malloc(std::size_t size);  // NOLINT(bugprone-reserved-identifier)
extern "C" void* malloc(std::size_t size) {        // NOLINT(misc-definitions-in-headers)
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace hilstation::sim {
namespace {

TEST(Spacecraft, DerivativesAndStepDoNotAllocateOnTheHeap) {
  if (!HILSTATION_COUNTS_MALLOC) GTEST_SKIP() << "malloc is AddressSanitizer's in this build";
  WheelAxes_B A(3, 4);
  A << 1, 0, 0, -0.5, 0, 1, 0, -0.5, 0, 0, 1, std::sqrt(0.5);
  const SpacecraftModel m(spacecraft_params(ModelProfile::Lab, A));
  SpacecraftState x = m.state_held_in_lvlh(Quaternion(0.4, 0.4, 0.4, std::sqrt(0.52)));
  x.wheel_speed_rad_s = WheelVector::Constant(4, 10.0);
  SpacecraftInput u;
  u.voltage_V << 2.0, -3.0, 0.5, 4.0;
  const long before = g_malloc_calls.load();
  double sink = 0.0;
  for (int k = 0; k < 100; ++k) {
    const StateDerivative dx = m.derivatives(k * 1e-3, x, u);
    sink += dx.omega_BI_B_dot_rad_s2.x();
    x = m.step(k * 1e-3, x, u, 1e-3);
    sink += m.angular_momentum_N(k * 1e-3, x).x() + m.kinetic_energy_J(x);
  }
  u.drive = WheelDrive::ReactionTorque;
  x = m.step(0.1, x, u, 1e-3);
  EXPECT_EQ(g_malloc_calls.load() - before, 0);
  // The instrumentation itself works: a dynamic Eigen vector does allocate.
  const Eigen::VectorXd probe = Eigen::VectorXd::Ones(16);
  EXPECT_GT(g_malloc_calls.load() - before, 0);
  sink += probe.sum();
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace hilstation::sim
