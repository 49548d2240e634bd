#pragma once
// Thesis §2.2.3-§2.2.4: adaptive sliding-mode formation keeping for a fully actuated follower.
//
//   ASMC   (§2.2.3): S = Lambda eps + deps                                   (Eqs. 2.32-2.33, Q4)
//                    U = -m_hat [Lambda deps + M - ddq_d] - G_hat - eta sw(S)  (Eq. 2.40)
//                    dm_hat = gamma1 S.[Lambda deps + M - ddq_d],  dG_hat = W S (Eq. 2.41)
//   ANTSMC (§2.2.4): S = eps + C deps^(p/q)                                  (Eq. 2.64)
//                    U = -m_hat [M + (q/p) C^-1 deps^(2-p/q) - ddq_d] - G_hat - eta sw(S)
//                                                                             (Eq. 2.71)
//                    dm_hat = gamma1 S.[deps + (p/q) C deps^(p/q-1) (M - ddq_d)]
//                    dG_hat = (p/q) W C deps^(p/q-1) S                        (Eq. 2.72)
// with eps = q - q_d, M = B^T [A X + E(X)] of the design model (sim/orbit/relative_orbit.hpp), and
// the result saturated per axis (Eq. 2.27). Fractional powers are real odd roots,
// sig^a(v) = sign(v) |v|^a, and deps^(p/q-1) = |deps|^((p-q)/q) (spec Remark 2.3-2.5, Q20), so
// the law is finite for every deps (no NaN at deps = 0 or deps < 0).
//
// Units (spec Q1): states enter in SI; the surface, the reference and M are expressed in the
// controller length unit L (length_unit_m, km in the thesis) before the gains act, so Table 2.1
// keeps its printed meaning in either unit. Forces (eta, G_hat, U) are N, m_hat is kg; m_hat
// times an acceleration in L/s^2 is converted to N with L. The controller is never told about
// actuator faults (spec §7) and adapts on its own command.
//
// Pure: no I/O, clock or allocation; the estimates are the only state.

#include <Eigen/Core>

#include "controllers/common/controller_types.hpp"
#include "sim/orbit/formation_reference.hpp"
#include "sim/orbit/relative_orbit.hpp"

namespace hilstation::controllers {

enum class FormationLaw : std::uint8_t {
  Asmc,    // linear surface, §2.2.3
  Antsmc,  // nonsingular terminal surface, §2.2.4
};

// The switching term replacing sgn(S) (spec §6.4, Q2: psi of Table 2.1 is the layer width).
enum class FormationSwitching : std::uint8_t {
  Sign,        // sgn(S), the printed equations (sgn(0) = 0)
  Saturation,  // sat(S / psi)
  Sigmoid,     // S / (|S| + psi)
};

// sw(S_i) for one axis.
double formation_switching(FormationSwitching kind, double surface, double width) noexcept;

// sig^a(v) = sign(v) |v|^a: the real odd root (p, q odd) of v^a; 0 at v = 0 for a > 0.
double signed_power(double value, double exponent) noexcept;

struct FormationSmcConfig {
  GainProfile profile = GainProfile::thesis;
  FormationLaw law = FormationLaw::Asmc;
  // ASMC: Lambda_i = C_i of Eq. 2.33 [1/s]. ANTSMC: C_i of Eq. 2.64 [L^(1-p/q) s^(p/q)].
  Eigen::Vector3d surface_gain = Eigen::Vector3d::Ones();
  int p = 11;  // ANTSMC exponents (Eq. 2.65), positive odd, 1 < p/q < 2
  int q = 9;
  double mass_adaptation_gain = 0.08;                                       // gamma1
  Eigen::Vector3d bound_adaptation_gain = Eigen::Vector3d::Constant(1e-7);  // W_i
  Eigen::Vector3d switching_gain_N = Eigen::Vector3d::Constant(0.1);        // eta_i
  FormationSwitching switching = FormationSwitching::Saturation;
  Eigen::Vector3d boundary_layer = Eigen::Vector3d::Constant(0.8);  // psi_i, units of S
  double thrust_limit_N = 0.01;                                     // N_i (Eq. 2.27)
  double length_unit_m = 1000.0;                                    // L (spec Q1)
  double initial_mass_kg = 10.0;                                    // m_hat(0), Eq. 2.88
  Eigen::Vector3d initial_bound_N = Eigen::Vector3d::Zero();        // G_hat(0)

  bool operator==(const FormationSmcConfig&) const = default;
};

// GainProfile::thesis: Table 2.1 for either law (C = 1 or 1e-3, p/q = 11/9, gamma1 = 0.08,
// W = 1e-7, psi = 0.8, eta = 0.1 N, N = 10 mN) in km, with sat(S/psi). In a sampled loop the
// ASMC removes only about half of a 100 m offset in 10 orbits (the psi layer makes its gain tiny)
// and the ANTSMC chatters at +-N without moving it (its terminal term dominates eta by ~1e3).
FormationSmcConfig table_2_1_config(FormationLaw law) noexcept;
// GainProfile::lab, SI (L = 1 m), for a 0.1 s loop and 10 mN: gamma1 and W of Table 2.1
// converted from km to m (gamma1 / 1e6, W / 1e3); ASMC Lambda = 2e-3 1/s, psi = 1e-3 m/s;
// ANTSMC C = 700, psi = 0.1 m: surfaces whose approach speed from 100 m (~0.2 m/s) the thrust
// can stop. docs/thesis-deviations.md gives the reasoning.
FormationSmcConfig lab_config(FormationLaw law) noexcept;

struct FormationEstimates {
  double mass_kg = 10.0;                              // m_hat_f
  Eigen::Vector3d bound_N = Eigen::Vector3d::Zero();  // G_hat
  bool operator==(const FormationEstimates&) const = default;
};

struct FormationSmcOutput {
  Eigen::Vector3d thrust_N = Eigen::Vector3d::Zero();               // sat_N(U), Eq. 2.27
  Eigen::Vector3d thrust_demand_N = Eigen::Vector3d::Zero();        // U before saturation
  Eigen::Vector3d surface = Eigen::Vector3d::Zero();                // S, in units of L (and s)
  FormationEstimates estimate_rates{0.0, Eigen::Vector3d::Zero()};  // Eq. 2.41 / 2.72
};

class FormationSmcController {
 public:
  // Every value finite; C_i, gamma1, W_i, eta_i, psi_i (unless Sign), N, L, m_hat(0) > 0;
  // for ANTSMC, p and q positive odd with q < p < 2q.
  static Result<FormationSmcController> make(const FormationSmcConfig& config,
                                             const sim::DesignModel& model);

  // The law at the current estimates, with the estimate rates; no state change.
  [[nodiscard]] FormationSmcOutput evaluate(const sim::RelativeState& X,
                                            const sim::FormationReferencePoint& ref) const noexcept;
  // evaluate(), then advance the estimates by dt_s (forward Euler, held over the sample).
  FormationSmcOutput step(const sim::RelativeState& X, const sim::FormationReferencePoint& ref,
                          double dt_s) noexcept;

  [[nodiscard]] const FormationEstimates& estimates() const noexcept { return estimates_; }
  [[nodiscard]] const FormationSmcConfig& config() const noexcept { return config_; }
  [[nodiscard]] const sim::DesignModel& model() const noexcept { return model_; }

 private:
  FormationSmcController(const FormationSmcConfig& config, const sim::DesignModel& model);

  struct Errors;  // eps, deps, M - ddq_d in units of L
  [[nodiscard]] Errors errors_in_length_unit(
      const sim::RelativeState& X, const sim::FormationReferencePoint& ref) const noexcept;
  void asmc(const Errors& e, FormationSmcOutput& out) const noexcept;
  void antsmc(const Errors& e, FormationSmcOutput& out) const noexcept;
  [[nodiscard]] Eigen::Vector3d switching_term_N(const Eigen::Vector3d& surface) const noexcept;

  FormationSmcConfig config_;
  sim::DesignModel model_;
  FormationEstimates estimates_;
};

}  // namespace hilstation::controllers
