// Tests for controllers/formation/underactuated_formation.hpp: spec ch3 AC-02 to AC-05, AC-07 to AC-09,
// the Table 3.2 surface checks of §5.4 and closed loops on the true model (§3.2).
#include "controllers/formation/underactuated_formation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <complex>

#include "sim/common/rk4_integrator.hpp"
#include "sim/orbit/formation_reference.hpp"

namespace hilstation::controllers {
namespace {

const double kN = sim::LeaderOrbit{}.perigee_rate_rad_s();

Eigen::VectorXd sorted_real_parts(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(M).eigenvalues();
  Eigen::VectorXd re = ev.real();
  std::sort(re.data(), re.data() + re.size());
  return re;
}

// AC-02: u_fy alone, Eq. 3.5, det = 12 n^4, rank 4.
TEST(UnderactuatedFormation, AlongTrackControllabilityMatrixMatchesEq3_5) {
  const double n = kN;
  const Eigen::MatrixXd C =
      controllability_matrix(in_plane_state_matrix(n), Eigen::Vector4d(0, 0, 0, 1));
  Eigen::Matrix4d expected;
  expected << 0, 0, 2 * n, 0, 0, 1, 0, -4 * n * n, 0, 2 * n, 0, -2 * n * n * n, 1, 0, -4 * n * n, 0;
  EXPECT_LT((C - expected).norm(), 1e-18);
  EXPECT_NEAR(C.determinant(), 12.0 * std::pow(n, 4), 1e-6 * 12.0 * std::pow(n, 4));
  EXPECT_EQ(numerical_rank(C), 4);
}

// AC-03: u_fx alone, Eq. 3.6, det = 0, rank 3, row 4 = -2n row 1.
TEST(UnderactuatedFormation, RadialControllabilityMatrixMatchesEq3_6AndLosesRank) {
  const double n = kN;
  const Eigen::MatrixXd C =
      controllability_matrix(in_plane_state_matrix(n), Eigen::Vector4d(0, 0, 1, 0));
  Eigen::Matrix4d expected;
  expected << 0, 1, 0, -n * n, 0, 0, -2 * n, 0, 1, 0, -n * n, 0, 0, -2 * n, 0, 2 * n * n * n;
  EXPECT_LT((C - expected).norm(), 1e-18);
  EXPECT_EQ(C.determinant(), 0.0);
  EXPECT_EQ(numerical_rank(C), 3);
  EXPECT_LT((C.row(3) + 2 * n * C.row(0)).norm(), 1e-20);
}

// AC-04: (s I - A_a)^-1 B_a, outputs (x, y), equals Eq. 3.3.
TEST(UnderactuatedFormation, TransferMatrixMatchesEq3_3) {
  const double n = kN;
  const std::complex<double> s(0.3 * n, 1.7 * n);
  const Eigen::Matrix4cd sI_A =
      s * Eigen::Matrix4cd::Identity() - in_plane_state_matrix(n).cast<std::complex<double>>();
  Eigen::Matrix<std::complex<double>, 4, 2> B = Eigen::Matrix<std::complex<double>, 4, 2>::Zero();
  B(2, 0) = 1.0;
  B(3, 1) = 1.0;
  const Eigen::Matrix2cd G = (sI_A.inverse() * B).topRows<2>();
  Eigen::Matrix2cd expected;
  expected << s * s, 2.0 * n * s, -2.0 * n * s, s * s - 3.0 * n * n;
  expected /= s * s * (s * s + n * n);
  EXPECT_LT((G - expected).norm(), 1e-12 * expected.norm());
}

// AC-05: T A_b T^-1 with X_b = [x, y, dy, dx] is Eq. 3.11 (with -(4n^2 + 1)), eig {0, 0, +-jn},
// T B_b = [0, 0, 0, -1].
TEST(UnderactuatedFormation, CaseIiTransformationGivesEq3_11) {
  const double n = kN;
  Eigen::Matrix4d A_b;
  A_b << 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, -2 * n, 3 * n * n, 0, 2 * n, 0;
  Eigen::Matrix4d T;
  T << 2 * n, 0, 1, 0, 0, 1, 0, 0, 1, 0, -2 * n, 0, 0, 0, 0, -1;
  const Eigen::Matrix4d A_bar = T * A_b * T.inverse();
  const double d = 4 * n * n + 1;
  Eigen::Matrix4d expected = Eigen::Matrix4d::Zero();
  expected(1, 0) = 1 / d;
  expected(1, 2) = -2 * n / d;
  expected(2, 3) = -d;
  expected(3, 0) = -2 * n * (1 + 3 * n * n) / d;
  expected(3, 2) = n * n / d;
  EXPECT_LT((A_bar - expected).norm(), 1e-15);
  EXPECT_EQ(T * Eigen::Vector4d(0, 0, 0, 1), Eigen::Vector4d(0, 0, 0, -1));
  const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(A_bar).eigenvalues();
  EXPECT_LT(ev.real().cwiseAbs().maxCoeff(), 1e-9);
  Eigen::Vector4d im = ev.imag().cwiseAbs();
  std::sort(im.data(), im.data() + 4);
  EXPECT_NEAR(im[3], n, 1e-9);
  EXPECT_LT(im[1], 1e-9);
}

// Spec §4: the partitioned blocks, and AC-07: rank ctrb(A11, A12) = 4 (Case I), 3 (Case II).
TEST(UnderactuatedFormation, PartitionedModelMatchesSpecBlocksAndAc07Ranks) {
  const double n = kN;
  const PartitionedModel I = partitioned_model(UnderactuatedCase::NoRadialThrust, n);
  Eigen::Matrix4d A11;
  A11 << 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 3 * n * n, 0, 0, 0;
  Matrix4x2 A12;
  A12 << 0, 0, 1, 0, 0, 1, 2 * n, 0;
  Matrix2x4 A21;
  A21 << 0, 0, 0, -2 * n, 0, 0, -n * n, 0;
  EXPECT_EQ(I.A11, A11);
  EXPECT_EQ(I.A12, A12);
  EXPECT_EQ(I.A21, A21);
  const PartitionedModel II = partitioned_model(UnderactuatedCase::NoAlongTrackThrust, n);
  A11 << 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0;
  A12 << 1, 0, 0, 0, 0, 1, -2 * n, 0;
  A21 << 3 * n * n, 0, 0, 2 * n, 0, 0, -n * n, 0;
  EXPECT_EQ(II.A11, A11);
  EXPECT_EQ(II.A12, A12);
  EXPECT_EQ(II.A21, A21);
  EXPECT_EQ(numerical_rank(controllability_matrix(I.A11, I.A12)), 4);
  EXPECT_EQ(numerical_rank(controllability_matrix(II.A11, II.A12)), 3);
}

// AC-08: Gamma = [[-K13, -K11, -K12, 2nK13, 1, 0], [-K23, -K21, -K22, 2nK23, 0, 1]].
TEST(UnderactuatedFormation, CaseIiSurfaceHasTheStructureOfEq3_27) {
  Matrix2x4 k;
  k << 0.3, -0.7, 1.1, 0, 2.0, 0.5, -0.9, 0;
  const Matrix2x6 G = surface_matrix(UnderactuatedCase::NoAlongTrackThrust, k, kN);
  Matrix2x6 expected;
  expected << -1.1, -0.3, 0.7, 2 * kN * 1.1, 1, 0, 0.9, -2.0, -0.5, -2 * kN * 0.9, 0, 1;
  EXPECT_LT((G - expected).norm(), 1e-15);
}

// AC-09: Table 3.2 satisfies Eq. 3.42; eta = 0.75 / 0.70, eta phi2 = 3.0 / 1.05.
TEST(UnderactuatedFormation, Table3_2GainsSatisfyReachingConditionsOfEq3_42) {
  const UnderactuatedConfig I =
      table_3_2_config(UnderactuatedCase::NoRadialThrust, Table3_2Reading::Printed, kN, 0.0);
  const UnderactuatedConfig II =
      table_3_2_config(UnderactuatedCase::NoAlongTrackThrust, Table3_2Reading::Printed, kN, 0.0);
  EXPECT_DOUBLE_EQ(switching_eta(I.phi), 0.75);
  EXPECT_DOUBLE_EQ(switching_eta(II.phi), 0.70);
  EXPECT_DOUBLE_EQ(I.switching_gain_m_s2, 3000.0);
  EXPECT_DOUBLE_EQ(II.switching_gain_m_s2, 1050.0);
  EXPECT_TRUE(reaching_conditions_hold(I.phi));
  EXPECT_TRUE(reaching_conditions_hold(II.phi));
  EXPECT_FALSE(reaching_conditions_hold({0.5, 4.0, 1.0, 0.5}));  // eta phi2 - phi3 < 0
}

// Spec §5.4: the printed readings are unstable on S = 0, the corrected ones are Hurwitz with
// the spec's eigenvalues.
TEST(UnderactuatedFormation, PrintedTable3_2SurfacesAreUnstableAndCorrectedOnesHurwitz) {
  const auto eig = [](UnderactuatedCase c, Table3_2Reading r) {
    return sorted_real_parts(sliding_dynamics(c, table_3_2_config(c, r, kN, 0.0).k, kN));
  };
  const Eigen::VectorXd I_printed =
      eig(UnderactuatedCase::NoRadialThrust, Table3_2Reading::Printed);
  EXPECT_NEAR(I_printed[3], 1.956, 1e-3);
  EXPECT_NEAR(I_printed[2], 5.24e-3, 1e-5);
  const Eigen::VectorXd I_fixed =
      eig(UnderactuatedCase::NoRadialThrust, Table3_2Reading::Corrected);
  EXPECT_NEAR(I_fixed[0], -3.747e-2, 1e-5);
  EXPECT_NEAR(I_fixed[1], -2.214e-3, 1e-6);
  EXPECT_NEAR(I_fixed[3], -7.88e-5, 1e-7);
  const Eigen::VectorXd II_printed =
      eig(UnderactuatedCase::NoAlongTrackThrust, Table3_2Reading::Printed);
  EXPECT_NEAR(II_printed[2], 3.6e-3, 1e-4);
  EXPECT_NEAR(II_printed[0], -8.0e-4, 1e-4);
  const Eigen::VectorXd II_fixed =
      eig(UnderactuatedCase::NoAlongTrackThrust, Table3_2Reading::Corrected);
  EXPECT_LT(II_fixed.maxCoeff(), -1.2e-3);
  EXPECT_NEAR(II_fixed.minCoeff(), -1.4e-3, 1e-4);
}

struct LoopResult {
  Eigen::Vector3d max_error_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_v_m_s = Eigen::Vector3d::Zero();
};

// Closed loop on the true model (circular leader, no disturbance) from Eq. 3.55, sampled at dt.
LoopResult run_loop(const UnderactuatedConfig& config, double orbits, double dt_s) {
  const sim::LeaderOrbit orbit;
  const auto ctl = UnderactuatedFormationController::make(config, kN);
  EXPECT_TRUE(ctl.has_value());
  const sim::FormationGeometry pcf{sim::FormationShape::ProjectedCircular, 1000.0, 0.0};
  sim::TrueOrbitState s =
      sim::true_state_at_perigee(orbit, sim::formation_reference(pcf, kN, 0.0).state());
  LoopResult r;
  const auto steps = static_cast<int>(orbits * orbit.period_s() / dt_s);
  for (int k = 0; k < steps; ++k) {
    const double t_s = k * dt_s;
    const sim::RelativeState X = sim::relative_state_of(s);
    const sim::FormationReferencePoint ref = sim::formation_reference(pcf, kN, t_s);
    r.max_error_m = r.max_error_m.cwiseMax((X.head<3>() - ref.position_m).cwiseAbs());
    const Eigen::Vector3d a = ctl->command(X, ref).accel_cmd_m_s2;
    r.delta_v_m_s += a.cwiseAbs() * dt_s;
    const auto f = [&](double, const sim::TrueOrbitState& x) {
      return sim::true_model_derivative(orbit.grav_param_m3_s2, x, a, 1.0);
    };
    s = sim::Rk4Integrator::step(f, t_s, s, dt_s);
  }
  r.delta_v_m_s /= orbits;
  return r;
}

TEST(UnderactuatedFormation, SampledBoundaryLayerKeepsTheGainOfOneSampleAtMostOne) {
  const auto ctl = UnderactuatedFormationController::make(
      table_3_2_config(UnderactuatedCase::NoRadialThrust, Table3_2Reading::Corrected, kN, 1.0), kN);
  EXPECT_DOUBLE_EQ(ctl->boundary_layer_m_s(), 3000.0);
  const auto literal = UnderactuatedFormationController::make(
      table_3_2_config(UnderactuatedCase::NoRadialThrust, Table3_2Reading::Corrected, kN, 0.0), kN);
  EXPECT_DOUBLE_EQ(literal->boundary_layer_m_s(), 1e-2);
}

// Corrected readings hold the PCF from Eq. 3.55 on the true model (metres as printed, where the
// sampled layer leaves S ~ T_s |L dX_d|; several times less with the reference feed-forward), the
// missing thruster never used; the printed readings lose the formation.
TEST(UnderactuatedFormation, CorrectedReadingsKeepTheFormationAndPrintedOnesLoseIt) {
  for (const UnderactuatedCase c :
       {UnderactuatedCase::NoRadialThrust, UnderactuatedCase::NoAlongTrackThrust}) {
    const int missing = c == UnderactuatedCase::NoRadialThrust ? 0 : 1;
    UnderactuatedConfig config = table_3_2_config(c, Table3_2Reading::Corrected, kN, 1.0);
    const LoopResult literal = run_loop(config, 2.0, 1.0);
    EXPECT_LT(literal.max_error_m.maxCoeff(), 5.0) << static_cast<int>(c);
    config.reference_feedforward = true;
    const LoopResult good = run_loop(config, 2.0, 1.0);
    EXPECT_LT(good.max_error_m.maxCoeff(), 0.3 * literal.max_error_m.maxCoeff());
    EXPECT_LT(good.max_error_m.maxCoeff(), 0.5) << static_cast<int>(c);
    EXPECT_EQ(good.delta_v_m_s[missing], 0.0);
    const LoopResult bad =
        run_loop(table_3_2_config(c, Table3_2Reading::Printed, kN, 1.0), 2.0, 1.0);
    EXPECT_GT(bad.max_error_m.maxCoeff(), 100.0 * literal.max_error_m.maxCoeff())
        << static_cast<int>(c);
  }
}

}  // namespace
}  // namespace hilstation::controllers
