#include "daemon/console/command_parser.hpp"

#include <charconv>
#include <stdexcept>
#include <vector>

namespace hilstation::daemon {
namespace {

constexpr std::string_view kForms =
    "fault SPEC | clear TARGET | target euler X Y Z | target quat Q1 Q2 Q3 Q4 | target X Y | "
    "mark TEXT | stop";

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(s[i])) ++i;
    const std::size_t from = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    if (i > from) out.push_back(s.substr(from, i - from));
  }
  return out;
}

ParsedCommand error(std::string why) { return {std::nullopt, std::move(why)}; }

bool printable(std::string_view s) {
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 && c != '\t') return false;
  }
  return true;
}

ParsedCommand parse_fault(SessionCommand c, std::string_view spec) {
  c.kind = CommandKind::Fault;
  c.starts_now = spec.find('@') == std::string_view::npos;
  try {
    c.fault = parse_fault_spec(c.starts_now ? std::string(spec) + "@0" : std::string(spec));
  } catch (const std::invalid_argument& e) {
    std::string why = e.what();  // without the "@0" that stood for "now"
    if (const auto at = why.find(std::string(spec) + "@0"); c.starts_now && at != std::string::npos) {
      why.erase(at + spec.size(), 2);
    }
    return error(why);
  }
  if (c.starts_now) c.fault.text = std::string(spec);  // the session stamps "@<time>"
  return {std::move(c), {}};
}

ParsedCommand parse_clear(SessionCommand c, std::string_view target) {
  c.kind = CommandKind::Clear;
  if (target == "all") {
    c.clear_all = true;
    return {std::move(c), {}};
  }
  try {
    std::tie(c.clear_target, c.clear_channel) = parse_fault_target(target);
  } catch (const std::invalid_argument& e) {
    return error(std::string("clear: ") + e.what() + "; or `clear all`");
  }
  return {std::move(c), {}};
}

ParsedCommand parse_target(SessionCommand c, const std::vector<std::string_view>& w) {
  c.kind = CommandKind::Target;
  std::size_t first = 1;
  std::size_t count = 2;
  c.target_form = TargetForm::PositionM;
  if (w.size() > 1 && w[1] == "euler") {
    c.target_form = TargetForm::EulerDeg;
    first = 2;
    count = 3;
  } else if (w.size() > 1 && w[1] == "quat") {
    c.target_form = TargetForm::Quaternion;
    first = 2;
    count = 4;
  }
  if (w.size() != first + count) {
    return error("target takes `target euler X Y Z` (deg), `target quat Q1 Q2 Q3 Q4` or "
                 "`target X Y` (m); got " + std::to_string(w.size() - 1) + " words");
  }
  for (std::size_t k = 0; k < count; ++k) {
    const std::string_view t = w[first + k];
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc{} || end != t.data() + t.size()) {
      return error("target: \"" + std::string(t) + "\" is not a number");
    }
    c.target[k] = v;
  }
  c.target_size = static_cast<int>(count);
  return {std::move(c), {}};
}

}  // namespace

ParsedCommand parse_command(std::string_view text) {
  if (text.size() > kMaxCommandBytes) {
    return error("command longer than " + std::to_string(kMaxCommandBytes) + " bytes");
  }
  const std::string_view line = trim(text);
  if (!printable(line)) return error("command contains control characters");
  const std::vector<std::string_view> w = words(line);
  if (w.empty()) return error(std::string("empty command; commands: ") + std::string(kForms));
  SessionCommand c;
  c.text = std::string(line);
  const std::string_view verb = w[0];
  if (verb == "fault" || verb == "clear") {
    if (w.size() != 2) return error(std::string(verb) + " takes one word: " + std::string(verb) +
                                    (verb == "fault" ? " SPEC (e.g. wheel1:bias=0.1)" : " TARGET"));
    return verb == "fault" ? parse_fault(std::move(c), w[1]) : parse_clear(std::move(c), w[1]);
  }
  if (verb == "target") return parse_target(std::move(c), w);
  if (verb == "mark") {
    const std::string_view note = trim(line.substr(4));
    if (note.empty()) return error("mark takes a note: mark TEXT");
    if (note.size() > kMaxMarkBytes) {
      return error("mark: the note is longer than " + std::to_string(kMaxMarkBytes) + " bytes");
    }
    c.kind = CommandKind::Mark;
    c.note = std::string(note);
    return {std::move(c), {}};
  }
  if (verb == "stop") {
    if (w.size() != 1) return error("stop takes no arguments");
    c.kind = CommandKind::Stop;
    return {std::move(c), {}};
  }
  return error("unknown command \"" + std::string(verb) + "\"; commands: " + std::string(kForms));
}

}  // namespace hilstation::daemon
