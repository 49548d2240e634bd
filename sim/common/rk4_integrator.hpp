#pragma once
// Classical fourth-order Runge-Kutta step, generic over the state type.
//
// Requirements on the model: f(t_s, x) returns a derivative D; D supports D + D and
// double * D; State supports State + D (advance by an increment). Eigen vectors satisfy this
// as they are (State = D = Eigen::Vector...), and so do the aggregate states of sim/ models,
// which define those operators next to their types. The input to the model is held constant
// over the step (zero-order hold), which is what a sampled controller does.
//
// Pure: no allocation beyond what State and D do themselves, no state, noexcept if f is.

#include <type_traits>

namespace hilstation::sim {

class Rk4Integrator {
 public:
  // One step of length dt_s from (t_s, x).
  template <class F, class State>
  static State step(const F& f, double t_s, const State& x, double dt_s) {
    return step_from(f, t_s, x, f(t_s, x), dt_s);
  }

  // The same step, given k1 = f(t_s, x): for a caller that needs the derivative at the start for
  // more than the step.
  template <class F, class State, class D>
  static State step_from(const F& f, double t_s, const State& x, const D& k1, double dt_s) {
    const double h = dt_s;
    const State x2 = x + (0.5 * h) * k1;
    const D k2 = f(t_s + 0.5 * h, x2);
    const State x3 = x + (0.5 * h) * k2;
    const D k3 = f(t_s + 0.5 * h, x3);
    const State x4 = x + h * k3;
    const D k4 = f(t_s + h, x4);
    const D sum = k1 + 2.0 * k2 + 2.0 * k3 + k4;
    return x + (h / 6.0) * sum;
  }

  // step_count steps of dt_s from (t0_s, x0); returns the state at t0_s + step_count * dt_s.
  template <class F, class State>
  static State integrate(const F& f, double t0_s, const State& x0, double dt_s, int step_count) {
    State x = x0;
    for (int i = 0; i < step_count; ++i) {
      x = step(f, t0_s + i * dt_s, x, dt_s);
    }
    return x;
  }
};

}  // namespace hilstation::sim
