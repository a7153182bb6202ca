// Controller core I/O: everything that enters and leaves one 16 ms step.
// Plain, trivially copyable structs: the same input sequence gives the same outputs.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"
#include "vigil/motion/move.hpp"
#include "vigil/protocol/move.hpp"
#include "vigil/protocol/robot_state.hpp"
#include "vigil/protocol/vocabulary.hpp"

namespace vigil::firmware {

// The controller's vocabulary, defined once in common/protocol (the wire uses the same).
using protocol::AckCode;
using protocol::Mode;
using protocol::MoveType;
using protocol::StopReason;
using protocol::Supervision;
using protocol::to_string;
/// What a PC message is about (protocol::RequestKind).
using HostMessageKind = protocol::RequestKind;

enum class JogMode : std::uint8_t { None = 0, Joint = 1, World = 2, Tool = 3 };

/// Pendant state sampled this cycle (held keys, not edges: the core detects edges).
struct PendantInput {
  Mode mode_switch = Mode::Auto;
  JogMode jog_mode = JogMode::None;
  std::uint8_t jog_axis =
      0;  ///< joint index, or 0..2 = X,Y,Z translation, 3..5 = rotation about X,Y,Z
  std::int8_t jog_direction = 0;  ///< -1, 0, +1 (0: no key held)
  Scalar jog_speed_pct = 0.0;     ///< pendant speed, 0..100 %
  bool estop_pressed = false;
  bool reset_pressed = false;  ///< operator reset: clears a latched stop
  bool start_pressed = false;  ///< program start (edge): restarts the loaded program in AUTO
};

/// Measured plant state, from the emulated servo (sim_controller).
struct PlantFeedback {
  JointArray q_rad{};
  JointArray qd_rad_s{};
};

/// A move as the program or the PC gives it (the one definition, vigil/protocol/move.hpp).
using MoveSpec = protocol::Move;

/// The watchdog's decision as carried in every heartbeat (docs/firmware.md, "The decision in
/// every heartbeat").
struct HeartbeatDecision {
  bool estop_wanted = false;
  std::uint32_t estop_seq = 0;          ///< the EStop request of this decision
  Scalar monitor_speed_pct = 100.0;     ///< the monitor-speed target
  std::uint32_t monitor_speed_seq = 0;  ///< the MonitorSpeed request that carried it
  std::uint8_t beep_level = 0;          ///< 0 = silent .. 10 = continuous
  std::uint16_t message_code = 0;
  std::uint32_t feedback_seq = 0;  ///< the PendantFeedback request that carried them
};

/// One message from the PC, already decoded from the wire.
struct HostMessage {
  HostMessageKind kind = HostMessageKind::Heartbeat;
  std::uint32_t seq = 0;             ///< per-kind sequence number (stale ones are rejected)
  std::int64_t send_time_ns = 0;     ///< PC send time
  std::uint32_t last_state_seq = 0;  ///< heartbeat: last state sequence the PC saw (0 = none)
  /// Heartbeat: the PC's current decision, each part with the sequence number (this core's
  /// numbering, 0 = none yet) of the request of that kind that carried the same decision. The
  /// core applies such a copy as that request, once, whichever copy arrives first.
  HeartbeatDecision decision{};
  Scalar monitor_speed_pct = 100.0;  ///< MonitorSpeed
  std::uint8_t beep_level = 0;       ///< PendantFeedback: 0 = silent .. 10 = continuous
  std::uint16_t message_code = 0;    ///< PendantFeedback: code shown on the pendant
  MoveSpec move{};                   ///< Motion
};

struct StepInput {
  std::int64_t time_ns = 0;  ///< controller monotonic time at cycle start
  PlantFeedback plant{};
  PendantInput pendant{};
  FixedVector<HostMessage, kMaxHostMessagesPerCycle> host{};
  /// Sequence number of the RobotState the link published from the previous cycle's output
  /// (0 = none): the core maps it to that cycle's time for the echo age.
  std::uint32_t published_state_seq = 0;
};

struct Ack {
  HostMessageKind kind = HostMessageKind::Heartbeat;
  std::uint32_t seq = 0;
  AckCode code = AckCode::Accepted;
};

/// The executor behind the published motion (RobotState::motion: spec, start and destination,
/// path parameter and speed, queue length, the next motion): what the in-process watchdog
/// copies to predict the path bit-identically (docs/firmware.md, "What the watchdog copies").
struct CurrentMotion {
  bool active = false;  ///< a move is in progress (possibly held)
  bool held = false;    ///< stopped on its path (mode switch, heartbeat, fault)
  /// Exact executor state: copy it and run motion::predict() to get the future path.
  motion::MoveState state{};
  /// Monitor speed slew + heartbeat scale, stepped before the move each cycle.
  motion::SpeedState speed{};
};

/// Where the loaded program is.
enum class ProgramState : std::uint8_t {
  None = 0,   ///< no program loaded
  Ready = 1,  ///< loaded, not started yet
  Running = 2,
  Completed = 3,  ///< ran to its end
  Aborted = 4,    ///< flushed by a fault stop; a pendant start restarts it
};
const char* to_string(ProgramState s) noexcept;

/// One cycle's output: the state sample the PC sees (the protocol::RobotState base, filled by
/// the core but for what the link stamps: seq, publish_time_ns, the heartbeat echo and the cell
/// identity) and, beside it, what stays in the controller, its tests and the trace.
struct StepOutput : protocol::RobotState {
  JointArray qd_cmd_rad_s{};                             ///< (q_cmd - previous q_cmd) / cycle
  Supervision heartbeat_supervision = Supervision::Off;  ///< the heartbeat age alone
  std::uint32_t echo_unknown = 0;      ///< heartbeats echoing a state seq not in the ring (no echo)
  std::uint32_t heartbeat_estops = 0;  ///< accepted heartbeats whose decision wanted the e-stop
  bool estop_from_heartbeat =
      false;                ///< the EStopHost latch was first set by a heartbeat's decision
  CurrentMotion current{};  ///< the executor behind RobotState::motion
  JogMode jog_mode = JogMode::None;  ///< for the trace only: the watchdog does not read it
  StopReason last_stop_reason = StopReason::None;  ///< most recent non-None stop_reason (kept)
  std::uint32_t stops = 0;  ///< times stop_reason changed from None to a reason
  ProgramState program_state = ProgramState::None;
  std::uint32_t program_counter = 0;  ///< next program instruction to queue
  bool jog_blocked = false;           ///< jog stopped at a joint limit / IK boundary until release
  FixedVector<Ack, kMaxAcksPerCycle> acks{};

  /// The sample to publish (the link then stamps its own fields).
  [[nodiscard]] const protocol::RobotState& published() const noexcept { return *this; }
};

static_assert(std::is_trivially_copyable_v<StepInput>);
static_assert(std::is_trivially_copyable_v<StepOutput>);

}  // namespace vigil::firmware
