#pragma once
// Thesis §2.1.4: the desired relative trajectories (Eqs. 2.8-2.9) and the reconfiguration
// schedule of §2.3.1. Both are free Hill/Clohessy-Wiltshire solutions with rate n (no drift:
// dy = -2 n x), so a follower on them needs no thrust in the linear model.
//
//   circular formation (CF), x^2 + y^2 + z^2 = r^2:   (r/2)[sin, 2 cos, sqrt(3) sin](n t + phi)
//   projected circular (PCF), y^2 + z^2 = r^2:        (r/2)[sin, 2 cos, 2 sin](n t + phi)

#include <Eigen/Core>
#include <vector>

#include "sim/orbit/relative_orbit.hpp"

namespace hilstation::sim {

enum class FormationShape {
  Circular,           // Eq. 2.8
  ProjectedCircular,  // Eq. 2.9
};

struct FormationGeometry {
  FormationShape shape = FormationShape::ProjectedCircular;
  double radius_m = 1000.0;  // r_dc or r_dpc
  double phase_rad = 0.0;    // phi, at the leader's equator crossing
  bool operator==(const FormationGeometry&) const = default;
};

// q_d, dq_d and ddq_d at one instant (spec ch2 §4, analytic derivatives).
struct FormationReferencePoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();

  // X_d = [q_d; dq_d] in the design-model ordering.
  [[nodiscard]] RelativeState state() const noexcept;
};

// Eq. 2.8 or 2.9 at time t_s with reference rate n.
FormationReferencePoint formation_reference(const FormationGeometry& geometry, double rate_rad_s,
                                            double t_s) noexcept;

// A piecewise-constant sequence of geometries: the reference steps to geometry k at start_s
// (spec Q17: step changes, "after N orbits" read as t = N orbits from t = 0).
struct FormationStep {
  double start_s = 0.0;
  FormationGeometry geometry;
};

class FormationSchedule {
 public:
  // steps must be non-empty with strictly increasing start_s and the first at 0; assertion.
  FormationSchedule(double rate_rad_s, std::vector<FormationStep> steps);

  // Thesis §2.3.1 reconfiguration: PCF 1 km, PCF 10 km after 2 orbits, CF 20 km after 6 orbits.
  static FormationSchedule thesis_reconfiguration(double rate_rad_s);
  // A single geometry for all time (formation keeping).
  static FormationSchedule keeping(double rate_rad_s, const FormationGeometry& geometry);

  [[nodiscard]] const FormationGeometry& geometry_at(double t_s) const noexcept;
  [[nodiscard]] FormationReferencePoint at(double t_s) const noexcept;
  [[nodiscard]] double rate_rad_s() const noexcept { return rate_rad_s_; }

 private:
  double rate_rad_s_;
  std::vector<FormationStep> steps_;
};

}  // namespace hilstation::sim
