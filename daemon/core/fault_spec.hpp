#pragma once
// Fault injection grammar shared by `hilstation run` (applied on the host side, as the thesis
// did) and `hilstation emulate` (applied inside the emulated board):
//
//   TARGET:KIND[=VALUE]@START[-END]       times in seconds from session start
//
//   wheelN:bias=V      add V volts to wheel N's command
//   wheelN:scale=G     effectiveness G (0..1): the wheel delivers G times its torque
//   wheelN:fail        open windings: 0 V, no motor torque, the wheel coasts on friction
//   wheelN:short       shorted windings: back-EMF brakes the wheel hard
//   wheelN:stuck       the wheel holds its last command
//   valveN:stuck       valve N holds its state;  valveN:fail  valve N stays closed
//   thrusterN:scale=G  formation thruster N (1 = x radial, 2 = y along-track, 3 = z cross-track)
//                      delivers G times its command (thesis §2.3.2 loss of effectiveness)
//   thrusterN:stuck    thruster N holds the command of the fault instant (lock in place)
//   thrusterN:float    thruster N delivers nothing (float / total failure)
//   link:loss=P        each frame lost with probability P;  link:corrupt=P  a byte flipped
//   link:drop          outage: nothing crosses the link
//   link:latency=MS    extra one-way latency [ms]
//   board:silent       the board stops answering (keeps obeying its watchdog)
//   camera:drop        the camera delivers no frames
//   ledN:fail          platform LED N (1..6, the marker's order) is off: the camera sees the others

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hilstation::daemon {

enum class FaultTarget { Wheel, Valve, Link, Board, Camera, Thruster, Led };
enum class FaultKind { Bias, Scale, Fail, Short, Stuck, Loss, Corrupt, Drop, Latency, Silent, Float };

struct FaultSpec {
  std::string text;  // as the user wrote it, for logs and summary.json
  FaultTarget target = FaultTarget::Wheel;
  int channel = 0;  // 1-based wheel, valve or thruster number; 0 for link, board and camera
  FaultKind kind = FaultKind::Fail;
  double value = 0.0;
  double start_s = 0.0;
  std::optional<double> end_s;  // open-ended when absent

  [[nodiscard]] bool active_at(double t_s) const noexcept {
    return t_s >= start_s && (!end_s || t_s < *end_s);
  }
  bool operator==(const FaultSpec&) const = default;
};

// Throws std::invalid_argument with a message quoting the spec and saying what is wrong.
[[nodiscard]] FaultSpec parse_fault_spec(std::string_view text);
[[nodiscard]] std::vector<FaultSpec> parse_fault_specs(const std::vector<std::string>& texts);
// A bare target ("wheel2", "link"): its kind and 1-based channel (0 for link, board, camera).
// Throws std::invalid_argument saying what is wrong.
[[nodiscard]] std::pair<FaultTarget, int> parse_fault_target(std::string_view text);
// The specs as the user wrote them: parse_fault_specs(fault_texts(f)) == f.
[[nodiscard]] std::vector<std::string> fault_texts(const std::vector<FaultSpec>& faults);

// What the camera faults of a list do at t_s: camera:drop (no frame) and ledN:fail (the first
// LED off; the synthetic camera hides one at a time).
struct CameraFaults {
  bool dropped = false;
  std::optional<std::size_t> led_off;  // 0-based LED index
};
[[nodiscard]] CameraFaults camera_faults_at(const std::vector<FaultSpec>& faults, double t_s) noexcept;

}  // namespace hilstation::daemon
