#include "sim/orbit/formation_reference.hpp"

#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>

namespace hilstation::sim {

RelativeState FormationReferencePoint::state() const noexcept {
  RelativeState X;
  X << position_m, velocity_m_s;
  return X;
}

FormationReferencePoint formation_reference(const FormationGeometry& geometry, double rate_rad_s,
                                            double t_s) noexcept {
  const double n = rate_rad_s;
  const double r = geometry.radius_m;
  const double k_z =
      geometry.shape == FormationShape::Circular ? std::sqrt(3.0) : 2.0;  // Eq. 2.8 vs 2.9
  const double s = std::sin(n * t_s + geometry.phase_rad);
  const double c = std::cos(n * t_s + geometry.phase_rad);
  const Eigen::Vector3d shape_sin(0.5 * r, 0.0, 0.5 * k_z * r);  // coefficients of sin
  const Eigen::Vector3d shape_cos(0.0, r, 0.0);                  // coefficients of cos
  FormationReferencePoint p;
  p.position_m = shape_sin * s + shape_cos * c;
  p.velocity_m_s = n * (shape_sin * c - shape_cos * s);
  p.acceleration_m_s2 = -n * n * p.position_m;
  return p;
}

FormationSchedule::FormationSchedule(double rate_rad_s, std::vector<FormationStep> steps)
    : rate_rad_s_(rate_rad_s), steps_(std::move(steps)) {
  assert(!steps_.empty() && steps_.front().start_s == 0.0);
  for (std::size_t i = 1; i < steps_.size(); ++i) {
    assert(steps_[i].start_s > steps_[i - 1].start_s);
  }
}

FormationSchedule FormationSchedule::thesis_reconfiguration(double rate_rad_s) {
  const double orbit_s = 2.0 * std::numbers::pi / rate_rad_s;
  return FormationSchedule(rate_rad_s,
                           {{0.0, {FormationShape::ProjectedCircular, 1000.0, 0.0}},
                            {2.0 * orbit_s, {FormationShape::ProjectedCircular, 10000.0, 0.0}},
                            {6.0 * orbit_s, {FormationShape::Circular, 20000.0, 0.0}}});
}

FormationSchedule FormationSchedule::keeping(double rate_rad_s, const FormationGeometry& geometry) {
  return FormationSchedule(rate_rad_s, {{0.0, geometry}});
}

const FormationGeometry& FormationSchedule::geometry_at(double t_s) const noexcept {
  std::size_t k = 0;
  while (k + 1 < steps_.size() && t_s >= steps_[k + 1].start_s) {
    ++k;
  }
  return steps_[k].geometry;
}

FormationReferencePoint FormationSchedule::at(double t_s) const noexcept {
  return formation_reference(geometry_at(t_s), rate_rad_s_, t_s);
}

}  // namespace hilstation::sim
