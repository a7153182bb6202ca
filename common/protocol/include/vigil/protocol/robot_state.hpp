// The controller's state sample: the one definition the firmware publishes (the base of
// firmware::StepOutput), the wire carries (topic "vigil_state", common/wire/idl/vigil.idl)
// and the watchdog reads. Trivially copyable, fixed size: no sample allocates.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"
#include "vigil/protocol/move.hpp"
#include "vigil/protocol/vocabulary.hpp"

namespace vigil::protocol {

/// The current AUTO motion (the executor behind it: firmware::CurrentMotion).
struct MotionState {
  Move spec{};                     ///< as queued (joint targets resolved for Cartesian moves)
  JointArray q_start_rad{};        ///< joints when the move started
  JointArray q_dest_rad{};         ///< resolved joint destination
  Scalar path_s = 0.0;             ///< path parameter 0..1
  Scalar path_sd_per_s = 0.0;      ///< d s / d t
  std::uint32_t queue_length = 0;  ///< instructions waiting behind this one
  bool stopping = false;           ///< the current move is in a controlled stop (held)
  /// The next joint/linear move after the current one: from the queue or, once it is empty,
  /// the running (or ready) program, at most kNextMotionLookahead instructions ahead (type
  /// None: none known). Cartesian targets unresolved (the controller resolves them when the
  /// move starts, nearest to the joints it then has).
  Move next{};
  Scalar next_delay_s = 0.0;  ///< DELAYs between the current move and `next`
};

/// Controller -> PC, every publish_every_cycles cycles. Topic "vigil_state".
struct RobotState {
  std::uint32_t seq = 0;                ///< +1 per published sample, from 1
  std::int64_t controller_time_ns = 0;  ///< controller CLOCK_MONOTONIC at the cycle start
  std::int64_t publish_time_ns = 0;     ///< controller CLOCK_MONOTONIC when written
  std::uint64_t cycle = 0;
  std::uint8_t dof = 7;
  JointArray q_cmd_rad{};   ///< position command to the servo (plant)
  JointArray q_meas_rad{};  ///< measured joints (with optional vibration noise)
  JointArray qd_meas_rad_s{};
  std::array<Scalar, 3> tool_p_m{};  ///< tool centre point, world (FK of the measured joints)
  std::array<Scalar, 4> tool_quat_wxyz{1, 0, 0, 0};
  Mode mode = Mode::Auto;
  bool estop_latched = false;
  bool moving = false;                   ///< a commanded joint speed above the standstill threshold
  Scalar monitor_speed_cmd_pct = 100.0;  ///< last accepted PC/operator request
  Scalar monitor_speed_eff_pct = 100.0;  ///< after heartbeat degradation and ramp
  Scalar heartbeat_scale = 1.0;          ///< 0..1 factor from the heartbeat curve
  Scalar heartbeat_target = 1.0;         ///< curve value the scale ramps towards
  Scalar monitor_speed_slewed_pct =
      100.0;  ///< slewed monitor speed; eff = slewed * heartbeat_scale
  std::int64_t heartbeat_age_ns = 0;
  Supervision supervision = Supervision::Off;  ///< the worse of the heartbeat and the echo state
  std::uint32_t degradations = 0;              ///< times supervision entered Late or Lost
  MotionState motion{};
  StopReason stop_reason = StopReason::None;
  std::uint16_t fault_code = 0;  ///< detail: native obstacle index, joint index, ...
  std::uint32_t instructions_done = 0;
  bool program_idle = true;     ///< queue empty and no move in progress
  std::uint8_t beep_level = 0;  ///< pendant feedback being shown
  std::uint16_t message_code = 0;
  /// Echo of the newest heartbeat the controller has taken (0 = none yet), for the PC's RTT.
  std::uint32_t echo_heartbeat_seq = 0;
  std::int64_t echo_heartbeat_send_time_ns = 0;  ///< the PC's own send time, echoed untouched
  /// Controller time between that heartbeat's delivery by the link and this sample's write:
  /// the PC subtracts it, so the RTT holds the network (and injected) delays only.
  std::int64_t echo_hold_ns = 0;
  /// SHA-256 of the cell and params the controller loaded (docs/cell.md, "Cell fingerprint");
  /// all zero: none published. The watchdog refuses to heartbeat a cell that is not its own.
  std::array<std::uint8_t, kCellFingerprintBytes> cell_fingerprint{};
  /// The controller's cell folder (the tail if longer), NUL-terminated.
  std::array<char, kCellLabelChars> cell_label{};
  /// Controller time since the cycle of the newest state the PC has echoed in a heartbeat
  /// (docs/firmware.md, "Echo age"), and that age's state on the echo thresholds.
  std::int64_t echo_age_ns = 0;
  Supervision echo_supervision = Supervision::Off;
};

static_assert(std::is_trivially_copyable_v<RobotState>);

}  // namespace vigil::protocol
