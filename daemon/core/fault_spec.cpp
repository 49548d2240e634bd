#include "daemon/core/fault_spec.hpp"

#include <charconv>
#include <stdexcept>
#include <tuple>

namespace hilstation::daemon {

namespace {

struct KindRule {
  std::string_view name;
  FaultKind kind;
  FaultTarget target;
  bool needs_value;
  double min_value;
  double max_value;
  std::string_view unit;
};

constexpr KindRule kRules[] = {
    {"bias", FaultKind::Bias, FaultTarget::Wheel, true, -24.0, 24.0, "V"},
    {"scale", FaultKind::Scale, FaultTarget::Wheel, true, 0.0, 1.0, ""},
    {"fail", FaultKind::Fail, FaultTarget::Wheel, false, 0, 0, ""},
    {"short", FaultKind::Short, FaultTarget::Wheel, false, 0, 0, ""},
    {"stuck", FaultKind::Stuck, FaultTarget::Wheel, false, 0, 0, ""},
    {"stuck", FaultKind::Stuck, FaultTarget::Valve, false, 0, 0, ""},
    {"fail", FaultKind::Fail, FaultTarget::Valve, false, 0, 0, ""},
    {"loss", FaultKind::Loss, FaultTarget::Link, true, 0.0, 1.0, ""},
    {"corrupt", FaultKind::Corrupt, FaultTarget::Link, true, 0.0, 1.0, ""},
    {"drop", FaultKind::Drop, FaultTarget::Link, false, 0, 0, ""},
    {"latency", FaultKind::Latency, FaultTarget::Link, true, 0.0, 10000.0, "ms"},
    {"silent", FaultKind::Silent, FaultTarget::Board, false, 0, 0, ""},
    {"drop", FaultKind::Drop, FaultTarget::Camera, false, 0, 0, ""},
    {"fail", FaultKind::Fail, FaultTarget::Led, false, 0, 0, ""},
    {"scale", FaultKind::Scale, FaultTarget::Thruster, true, 0.0, 1.0, ""},
    {"stuck", FaultKind::Stuck, FaultTarget::Thruster, false, 0, 0, ""},
    {"float", FaultKind::Float, FaultTarget::Thruster, false, 0, 0, ""},
};

[[noreturn]] void fail(std::string_view spec, const std::string& why) {
  throw std::invalid_argument("fault \"" + std::string(spec) + "\": " + why +
                              " (form TARGET:KIND[=VALUE]@START[-END], e.g. wheel1:bias=0.1@10-30)");
}

double number(std::string_view spec, std::string_view text, const char* what) {
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || text.empty()) {
    fail(spec, std::string(what) + " \"" + std::string(text) + "\" is not a number");
  }
  return value;
}

std::pair<FaultTarget, int> target_of(std::string_view spec, std::string_view text) {
  const auto channel = [&](std::string_view prefix, int max) {
    const auto digits = text.substr(prefix.size());
    int n = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (ec != std::errc{} || end != digits.data() + digits.size() || n < 1 || n > max) {
      fail(spec, std::string(prefix) + " number must be 1.." + std::to_string(max));
    }
    return n;
  };
  if (text.starts_with("wheel")) return {FaultTarget::Wheel, channel("wheel", 4)};
  if (text.starts_with("valve")) return {FaultTarget::Valve, channel("valve", 8)};
  if (text.starts_with("thruster")) return {FaultTarget::Thruster, channel("thruster", 3)};
  if (text.starts_with("led")) return {FaultTarget::Led, channel("led", 6)};
  if (text == "link") return {FaultTarget::Link, 0};
  if (text == "board") return {FaultTarget::Board, 0};
  if (text == "camera") return {FaultTarget::Camera, 0};
  fail(spec, "unknown target \"" + std::string(text) +
                 "\" (wheel1..wheel4, valve1..valve8, thruster1..thruster3, led1..led6, link, board, camera)");
}

}  // namespace

std::pair<FaultTarget, int> parse_fault_target(std::string_view text) {
  try {
    return target_of(text, text);
  } catch (const std::invalid_argument& e) {
    // target_of's message describes a whole spec; a bare target needs only its first part.
    const std::string what = e.what();
    throw std::invalid_argument(what.substr(0, what.find(" (form ")));
  }
}

FaultSpec parse_fault_spec(std::string_view text) {
  FaultSpec fault;
  fault.text = std::string(text);
  const auto colon = text.find(':');
  const auto at = text.find('@');
  if (colon == std::string_view::npos) fail(text, "missing ':' after the target");
  if (at == std::string_view::npos || at < colon) fail(text, "missing '@START' time");
  std::tie(fault.target, fault.channel) = target_of(text, text.substr(0, colon));

  std::string_view kind = text.substr(colon + 1, at - colon - 1);
  std::optional<std::string_view> value_text;
  if (const auto eq = kind.find('='); eq != std::string_view::npos) {
    value_text = kind.substr(eq + 1);
    kind = kind.substr(0, eq);
  }
  const KindRule* rule = nullptr;
  std::string allowed;
  for (const KindRule& r : kRules) {
    if (r.target != fault.target) continue;
    allowed += (allowed.empty() ? "" : ", ") + std::string(r.name);
    if (r.name == kind) rule = &r;
  }
  if (rule == nullptr) {
    fail(text, "unknown kind \"" + std::string(kind) + "\" for this target (allowed: " + allowed + ")");
  }
  fault.kind = rule->kind;
  if (rule->needs_value && !value_text) fail(text, std::string(rule->name) + " needs =VALUE");
  if (!rule->needs_value && value_text) fail(text, std::string(rule->name) + " takes no value");
  if (value_text) {
    fault.value = number(text, *value_text, "value");
    if (fault.value < rule->min_value || fault.value > rule->max_value) {
      fail(text, "value must be in [" + std::to_string(rule->min_value) + ", " +
                     std::to_string(rule->max_value) + "]" +
                     (rule->unit.empty() ? "" : " " + std::string(rule->unit)));
    }
  }

  const std::string_view times = text.substr(at + 1);
  if (times.starts_with('-')) fail(text, "start time must be >= 0 s");
  const auto dash = times.find('-');
  fault.start_s = number(text, times.substr(0, dash), "start time");
  if (dash != std::string_view::npos) fault.end_s = number(text, times.substr(dash + 1), "end time");
  if (fault.end_s && *fault.end_s <= fault.start_s) fail(text, "end time must be after start time");
  return fault;
}

std::vector<FaultSpec> parse_fault_specs(const std::vector<std::string>& texts) {
  std::vector<FaultSpec> faults;
  faults.reserve(texts.size());
  for (const auto& t : texts) faults.push_back(parse_fault_spec(t));
  return faults;
}

std::vector<std::string> fault_texts(const std::vector<FaultSpec>& faults) {
  std::vector<std::string> texts;
  texts.reserve(faults.size());
  for (const auto& f : faults) texts.push_back(f.text);
  return texts;
}

CameraFaults camera_faults_at(const std::vector<FaultSpec>& faults, double t_s) noexcept {
  CameraFaults c;
  for (const FaultSpec& f : faults) {
    if (!f.active_at(t_s)) continue;
    if (f.target == FaultTarget::Camera && f.kind == FaultKind::Drop) c.dropped = true;
    if (f.target == FaultTarget::Led && !c.led_off) c.led_off = static_cast<std::size_t>(f.channel - 1);
  }
  return c;
}

}  // namespace hilstation::daemon
