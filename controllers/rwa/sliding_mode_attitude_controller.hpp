#pragma once
// Thesis §4.2: fault-tolerant adaptive sliding-mode attitude law (Eqs. 4.29, 4.38-4.40), its
// torque->voltage conversion (Eq. 4.28) and the lab additions (boundary layer, limits, dead-zone
// compensation, null-space momentum management). PX4 RateControl shape: construct with gains,
// update(error, wheel speeds, dt) -> command, reset(), status(). Pure: no I/O, clock or logging.
//
//   sigma = omega_e + beta sgn(q4e) q_e                           (4.29), sgn(0) = +1 (4.30)
//   eta   = p0 + p1 |X|,  X = [q_v; omega_BL] (FLAG-11 option)     (4.38)
//   u_B   = -alpha sigma - (rho + 1) eta s(sigma)                  (the bracket of 4.39)
//   u_r   = A^T u_B                                                (4.39; pinv(A_e) u_B option)
//   drho/dt = -b1 rho + b2 eta |sigma|                             (4.40)
//   e_a   = Kb Omega - Ra Kt^-1 (u_r - tau_f)                      (4.28)
// s(sigma) is the element-wise sgn (sgn(0) = 0, FLAG-5) or, with a boundary layer,
// sat(sigma / epsilon).
//
// Time step rule: dt_s is the time since the previous update(). The first update after
// construction or reset() ignores dt_s and uses rho = rho0. Later updates first advance rho over
// the elapsed interval with forward Euler, using the sigma and eta of the previous update (the
// values that were held during the interval), then compute the output with the new rho.
// dt_s that is NaN, infinite or <= 0 advances nothing (counted); dt_s > max_dt_s is clamped to
// max_dt_s (counted), so a link stall cannot integrate one huge step.
//
// rho anti-windup: rho is kept in [0, rho_max]; with freeze_rho_when_saturated, a positive drho/dt
// is dropped while the previous output saturated a wheel (conditional integration; the leakage
// -b1 rho still acts). rho_max = +inf reproduces the printed law (bounded by its own leakage).
//
// Invalid input (a NaN or infinity in the error or wheel speeds): the command is all NaN
// ("no command": the board client substitutes the safe state and counts it), rho and the stored
// sigma are left untouched, and status().input_rejected is set.

#include <cstdint>
#include <limits>
#include <optional>

#include "controllers/common/controller_types.hpp"
#include "controllers/rwa/attitude_command.hpp"
#include "controllers/rwa/attitude_error.hpp"
#include "controllers/rwa/null_space_momentum.hpp"
#include "controllers/rwa/wheel_distribution.hpp"
#include "controllers/rwa/wheel_drive.hpp"

namespace hilstation::controllers {

enum class SwitchingFunction : std::uint8_t {
  sign,            // printed law: element-wise sgn(sigma)
  boundary_layer,  // sat(sigma / epsilon): continuous, for a sampled loop
};

enum class EtaState : std::uint8_t {
  thesis_qv_omega_BL,  // X = [q_v; omega_BL] exactly as Eq. 4.38 writes it (FLAG-11)
  error_qe_omega_e,    // X = [q_e; omega_e], the tracking-consistent variant
};

enum class Allocation : std::uint8_t {
  transpose,       // u_r = A^T u_B, as printed (Eq. 4.39)
  pseudo_inverse,  // u_r = (A diag(e))^+ u_B with the believed effectiveness e
};

// Everything the sliding-mode law needs, as plain data (see gain_profiles.hpp for the two
// named sets). Units: alpha [N m s/rad], beta [1/s], b1 [1/s], b2 [1/(N m rad)], p0, p1 [N m],
// boundary layer epsilon [rad/s] (sigma has the units of omega_e).
struct SmcConfig {
  GainProfile profile = GainProfile::custom;
  double alpha_Nm_s = 0.1;
  double beta_1_s = 0.6;
  double b1_1_s = 0.5;
  double b2_1_Nm = 2.5;
  double p0_Nm = 1.0;  // FLAG-12: printed "p1 = 1, p2 = 2" read as p0 = 1, p1 = 2
  double p1_Nm = 2.0;
  EtaState eta_state = EtaState::thesis_qv_omega_BL;
  SwitchingFunction switching = SwitchingFunction::sign;
  double boundary_layer_rad_s = 0.0;  // epsilon; used only with SwitchingFunction::boundary_layer
  Allocation allocation = Allocation::transpose;
  double rho0 = 0.0;
  double rho_max = std::numeric_limits<double>::infinity();
  bool freeze_rho_when_saturated = false;
  double max_dt_s = 0.5;  // largest adaptation step; b1 * max_dt_s < 1 is required
  // |beta q_e| in Eq. 4.29 is capped at this rate (infinity: as printed).
  double surface_rate_limit_rad_s = std::numeric_limits<double>::infinity();
  // Lab addition: -k_i * integral(sigma) rejects a constant torque (a bias fault) that a
  // boundary layer at 50 Hz leaves as a steady error; 0 = off (the thesis law).
  double integral_gain_Nm = 0.0;
  double integral_limit_Nm = 0.0;

  bool operator==(const SmcConfig&) const = default;
};

// Validated SmcConfig (style.md: a type with an invariant has a factory).
class SmcGains {
 public:
  // alpha, beta, b1, p0, max_dt_s > 0; b2, p1, rho0 >= 0; rho_max >= rho0 (may be +inf);
  // epsilon > 0 when the boundary layer is selected; b1 * max_dt_s < 1.
  static Result<SmcGains> make(const SmcConfig& config);
  [[nodiscard]] const SmcConfig& config() const noexcept { return config_; }

 private:
  explicit SmcGains(const SmcConfig& config) : config_(config) {}
  SmcConfig config_;
};


struct SmcStatus {
  GainProfile profile = GainProfile::custom;
  Eigen::Vector3d sigma_B_rad_s = Eigen::Vector3d::Zero();  // Eq. 4.29
  double sigma_norm_rad_s = 0.0;
  double sgn_q4e = 1.0;  // Eq. 4.30
  double eta_Nm = 0.0;   // Eq. 4.38
  double rho = 0.0;      // Eq. 4.40, the value used for the last output
  bool rho_at_limit = false;
  bool rho_frozen = false;  // the last step's positive drho/dt was dropped (anti-windup)
  WheelMask torque_saturated;
  WheelMask voltage_saturated;
  bool first_update = true;     // the last output used rho0 and ignored dt_s
  bool dt_rejected = false;     // the last dt_s was NaN, infinite or <= 0
  bool dt_clamped = false;      // the last dt_s exceeded max_dt_s
  bool input_rejected = false;  // the last input was not finite; output was NaN
  std::uint64_t update_count = 0;
  std::uint64_t dt_rejected_count = 0;
  std::uint64_t dt_clamped_count = 0;
  std::uint64_t input_rejected_count = 0;

  [[nodiscard]] bool any_saturated() const noexcept {
    return torque_saturated.any() || voltage_saturated.any();
  }
};

class SlidingModeAttitudeController {
 public:
  // drive and null_space (if given) must have A's wheel count (asserted).
  SlidingModeAttitudeController(const SmcGains& gains, const WheelDistribution& A,
                                const WheelDriveStage& drive,
                                std::optional<NullSpaceMomentumManager> null_space = std::nullopt);

  // One control step; see the header comment for the dt_s rule. Allocation-free.
  AttitudeCommand update(const AttitudeError& error, const WheelVector& wheel_speed_rad_s,
                    double dt_s) noexcept;
  // Back to the freshly constructed state: rho = rho0, next update is a first update.
  void reset() noexcept;
  [[nodiscard]] const SmcStatus& status() const noexcept { return status_; }

  // Believed wheel effectiveness (1 healthy, 0 failed), from the operator or a fault detector.
  // Used by Allocation::pseudo_inverse and the null-space term; the printed law never receives
  // fault information, so the thesis profile keeps all ones.
  void set_wheel_effectiveness(const WheelVector& effectiveness) noexcept;
  [[nodiscard]] const WheelVector& wheel_effectiveness() const noexcept { return effectiveness_; }

  [[nodiscard]] const SmcConfig& config() const noexcept { return gains_.config(); }
  [[nodiscard]] const WheelDistribution& distribution() const noexcept { return A_; }

 private:
  void refresh_allocation() noexcept;

  SmcGains gains_;
  WheelDistribution A_;
  WheelDriveStage drive_;
  std::optional<NullSpaceMomentumManager> null_space_;
  WheelVector effectiveness_;
  // From effectiveness_, recomputed when it is set: the allocation and the null-space projector.
  PseudoInverseAllocator allocator_;
  WheelMatrix null_space_projector_;
  SmcStatus status_;
  bool has_previous_ = false;
  bool previous_saturated_ = false;
  double rho_ = 0.0;
  double previous_eta_Nm_ = 0.0;
  double previous_sigma_norm_rad_s_ = 0.0;
  Eigen::Vector3d previous_sigma_B_rad_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_integral_rad_ = Eigen::Vector3d::Zero();
};

// The switching functions, exposed for tests.
double sgn_q4e(double q4e) noexcept;          // Eq. 4.30: +1 for q4e >= 0
double sgn_sigma(double sigma) noexcept;      // sgn with sgn(0) = 0 (FLAG-5)
double sat_unit(double x) noexcept;           // clamp(x, -1, 1)

}  // namespace hilstation::controllers
