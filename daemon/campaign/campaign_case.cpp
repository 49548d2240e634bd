// Drawing a case: a SplitMix64 stream seeded from (seed, draw) gives every perturbation in a
// fixed order, each one drawn whether it varies or not, so that widening one range leaves the
// others' values where they were.

#include "daemon/campaign/campaign_case.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <stdexcept>

namespace hilstation::daemon {

namespace {

// SplitMix64 (Steele, Lea, Flood 2014): one 64-bit state, a fixed output on every platform,
// which std::uniform_real_distribution does not promise.
class CaseStream {
 public:
  CaseStream(std::uint64_t seed, std::uint64_t draw) : state_(mix(seed ^ mix(draw + 1))) {}

  std::uint64_t next() noexcept { return mix(state_ += 0x9E3779B97F4A7C15ULL); }
  // Uniform in [0, 1) with 53 random bits.
  double unit() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double in(const DrawRange& r) noexcept { return r.lo + (r.hi - r.lo) * unit(); }

 private:
  static std::uint64_t mix(std::uint64_t z) noexcept {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

// The value as printed with `decimals` digits and read back: the case file shows exactly it.
double rounded(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return std::strtod(text, nullptr);
}

std::string printed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  std::string s = text;
  if (s.find('.') != std::string::npos) {  // 12.50 -> 12.5, 10.00 -> 10
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
  }
  return s;
}

constexpr int kTimeDecimals = 2;
constexpr int kValueDecimals = 3;
constexpr int kFractionDecimals = 5;
constexpr int kScaleDecimals = 4;

std::string fault_text(const CampaignCase& c) {
  std::string text = "wheel" + std::to_string(c.fault_wheel) + ":" + c.fault_kind;
  if (c.fault_kind == "scale" || c.fault_kind == "bias") {
    text += "=" + printed(c.fault_value, kValueDecimals);
  }
  text += "@" + printed(c.fault_onset_s, kTimeDecimals);
  if (c.fault_end_s) text += "-" + printed(*c.fault_end_s, kTimeDecimals);
  return text;
}

// A uniformly random axis (Archimedes: z uniform in [-1, 1], azimuth uniform) turned by the
// angle: the vector part of the initial attitude quaternion (Eq. 4.59's q_v).
std::array<double, 3> initial_q_vector(double angle_deg, double u_z, double u_phi) {
  const double z = 2.0 * u_z - 1.0;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = 2.0 * std::numbers::pi * u_phi;
  const double s = std::sin(0.5 * angle_deg * std::numbers::pi / 180.0);
  constexpr int kQuaternionDecimals = 6;
  std::array<double, 3> q{rounded(s * r * std::cos(phi), kQuaternionDecimals),
                          rounded(s * r * std::sin(phi), kQuaternionDecimals),
                          rounded(s * z, kQuaternionDecimals)};
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  if (norm > 1.0) {  // rounding near 180 deg: shrink into the unit ball
    for (double& v : q) v = std::trunc(v / norm * 1e6) / 1e6;
  }
  return q;
}

// The session of case `index` (its pair is index % pairs: sessions outer, laws inner).
const RwaConfig& session_of(const CampaignConfig& campaign, int index) {
  return campaign.sessions[static_cast<std::size_t>(index % campaign.pairs()) / campaign.laws.size()];
}

}  // namespace

std::string case_directory_name(int index) {
  char text[16];
  std::snprintf(text, sizeof text, "%05d", index);
  return text;
}

CampaignCase campaign_case(const CampaignConfig& campaign, int index) {
  if (index < 0 || index >= campaign.cases) {
    throw std::out_of_range("case " + std::to_string(index) + " is not in the campaign (0 to " +
                            std::to_string(campaign.cases - 1) + ")");
  }
  const int pairs = campaign.pairs();
  CampaignCase c;
  c.index = index;
  c.draw = index / pairs;
  const int pair = index % pairs;
  const RwaConfig& session = session_of(campaign, index);
  c.session = session.source;
  c.law = campaign.laws[static_cast<std::size_t>(pair) % campaign.laws.size()];
  c.configuration = std::string(configuration_name(session.configuration));

  CaseStream s(campaign.seed, static_cast<std::uint64_t>(c.draw));
  const FaultDraws& f = campaign.fault;
  const ConditionDraws& d = campaign.conditions;
  const auto pick = [&](std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(s.unit() * static_cast<double>(n)));
  };
  c.fault_kind = f.kinds[pick(f.kinds.size())];
  const int wheel = static_cast<int>(pick(static_cast<std::size_t>(session.wheel_count()))) + 1;
  const double scale = rounded(s.in(f.scale), kValueDecimals);
  const double bias = rounded(s.in(f.bias_V), kValueDecimals);
  const double onset = rounded(s.in(f.onset_s), kTimeDecimals);
  const double length = f.length_s ? rounded(s.in(*f.length_s), kTimeDecimals) : s.unit();
  if (c.fault_kind != "none") {
    c.fault_wheel = wheel;
    c.fault_value = c.fault_kind == "scale" ? scale : c.fault_kind == "bias" ? bias : 0.0;
    c.fault_onset_s = onset;
    if (f.length_s) c.fault_end_s = rounded(onset + length, kTimeDecimals);
    c.fault = fault_text(c);
  }

  c.loss = rounded(s.in(d.loss), kFractionDecimals);
  c.corrupt = rounded(s.in(d.corrupt), kFractionDecimals);
  const double latency = rounded(s.in(d.latency_ms.value_or(DrawRange{})), kTimeDecimals);
  if (d.latency_ms) c.latency_ms = latency;
  c.inertia_scale = rounded(s.in(d.inertia_scale), kScaleDecimals);
  c.motor_constant_scale = rounded(s.in(d.motor_constant_scale), kScaleDecimals);
  const double noise = rounded(s.in(d.tach_noise_rad_s.value_or(DrawRange{})), kScaleDecimals);
  if (d.tach_noise_rad_s) c.tach_noise_rad_s = noise;
  const double angle = s.in(d.initial_angle_deg.value_or(DrawRange{}));
  const double u_z = s.unit();
  const double u_phi = s.unit();
  if (d.initial_angle_deg) c.q0_vector = initial_q_vector(angle, u_z, u_phi);
  c.emulator_seed = s.next() >> 32;  // emulator.seed is a 32-bit integer
  return c;
}

RwaConfig case_session(const CampaignConfig& campaign, const CampaignCase& c) {
  RwaConfig s = session_of(campaign, c.index);
  s.law = c.law == "pd" ? AttitudeLaw::Pd : AttitudeLaw::SlidingMode;
  s.duration_s = campaign.duration_s;
  s.settle_band_deg = campaign.pass.band_deg;
  if (c.fault) s.host_faults.push_back(*c.fault);
  s.emulator.loss = c.loss;
  s.emulator.corrupt = c.corrupt;
  if (c.latency_ms) s.emulator.latency_ms = *c.latency_ms;
  if (c.tach_noise_rad_s) s.emulator.tach_noise_rad_s = *c.tach_noise_rad_s;
  s.emulator.motor_constant_scale = c.motor_constant_scale;
  s.emulator.seed = c.emulator_seed;
  s.inertia_scale = c.inertia_scale;
  if (c.q0_vector) s.q0_vector = *c.q0_vector;
  s.output.telemetry = campaign.keep_telemetry;
  s.output.figures = campaign.keep_figures;
  return s;
}

}  // namespace hilstation::daemon
