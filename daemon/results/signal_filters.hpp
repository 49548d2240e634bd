#pragma once
// Filters for figures of merit computed after a run (no hot path): the part of a sampled signal
// above a cutoff, for chatter indices (docs/performance.md, "Chatter index").

#include <span>
#include <vector>

namespace hilstation::daemon {

// x minus its zero-phase low-pass at cutoff_Hz: a second-order Butterworth (bilinear transform at
// sample_rate_Hz) run forward then backward, each pass started in steady state at its first
// sample, so a step or a slow ramp leaves no transient. Non-finite samples are held at the last
// finite one. Empty for fewer than 2 samples or a cutoff at or above the Nyquist rate.
[[nodiscard]] std::vector<double> above_cutoff(std::span<const double> x, double sample_rate_Hz,
                                               double cutoff_Hz);

}  // namespace hilstation::daemon
