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

/// The current AUTO motion, as the watchdog reads it to predict the path.
struct CurrentMotion {
  MoveSpec spec{};                 ///< as queued (joint targets resolved for Cartesian moves)
  JointArray q_start_rad{};        ///< joints when the move started
  JointArray q_dest_rad{};         ///< resolved joint destination
  Scalar path_s = 0.0;             ///< path parameter 0..1
  Scalar path_sd = 0.0;            ///< d s / d t, 1/s
  std::uint32_t queue_length = 0;  ///< instructions waiting behind this one
  /// The next motion after this one: the first joint or straight-line move waiting in the
  /// queue or, once the queue is empty, in the running (or ready) program, looking at most
  /// kNextMotionLookahead instructions ahead. Cartesian targets are not resolved yet (the
  /// firmware resolves them when the move starts, nearest to the joints it then has).
  /// type None: nothing known ahead. The watchdog predicts across the end of the current move.
  MoveSpec next{};
  Scalar next_delay_s = 0.0;  ///< DELAYs queued between the current move and `next`
  bool active = false;        ///< a move is in progress (possibly held)
  bool held = false;          ///< stopped on its path (mode switch, heartbeat, fault)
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

struct StepOutput {
  std::uint64_t cycle = 0;
  std::int64_t time_ns = 0;
  JointArray q_cmd_rad{};   ///< position command to the servo (plant)
  JointArray q_meas_rad{};  ///< measured joints (with optional vibration noise)
  JointArray qd_meas_rad_s{};
  JointArray qd_cmd_rad_s{};         ///< (q_cmd - previous q_cmd) / cycle
  std::array<Scalar, 3> tool_p_m{};  ///< tool centre point, world
  std::array<Scalar, 4> tool_quat_wxyz{1, 0, 0, 0};
  Mode mode = Mode::Auto;
  bool estop_latched = false;
  bool moving = false;                   ///< any joint speed above the standstill threshold
  Scalar monitor_speed_cmd_pct = 100.0;  ///< last accepted PC/operator request
  Scalar monitor_speed_eff_pct = 100.0;  ///< after heartbeat degradation and ramp
  Scalar heartbeat_scale = 1.0;          ///< 0..1 factor from the heartbeat curve
  std::int64_t heartbeat_age_ns = 0;
  Supervision supervision = Supervision::Off;  ///< the worse of the heartbeat and the echo state
  std::uint32_t degradations = 0;              ///< times supervision entered Late or Lost
  /// Controller time since the cycle of the newest state the PC has echoed (from the start
  /// while none has been echoed); echo_supervision is its state on the echo thresholds.
  std::int64_t echo_age_ns = 0;
  Supervision echo_supervision = Supervision::Off;
  Supervision heartbeat_supervision = Supervision::Off;  ///< the heartbeat age alone
  std::uint32_t echo_unknown = 0;      ///< heartbeats echoing a state seq not in the ring (no echo)
  std::uint32_t heartbeat_estops = 0;  ///< accepted heartbeats whose decision wanted the e-stop
  bool estop_from_heartbeat =
      false;  ///< the EStopHost latch was first set by a heartbeat's decision
  CurrentMotion motion{};
  JogMode jog_mode = JogMode::None;  ///< for the trace only: the watchdog does not read it
  StopReason stop_reason = StopReason::None;
  std::uint16_t fault_code = 0;  ///< detail: native obstacle index, joint index, ...
  StopReason last_stop_reason = StopReason::None;  ///< most recent non-None stop_reason (kept)
  std::uint32_t stops = 0;  ///< times stop_reason changed from None to a reason
  ProgramState program_state = ProgramState::None;
  std::uint32_t program_counter = 0;  ///< next program instruction to queue
  bool jog_blocked = false;           ///< jog stopped at a joint limit / IK boundary until release
  std::uint32_t instructions_done = 0;
  bool program_idle = true;     ///< queue empty and no move in progress
  std::uint8_t beep_level = 0;  ///< pendant feedback being shown
  std::uint16_t message_code = 0;
  FixedVector<Ack, kMaxAcksPerCycle> acks{};
};

static_assert(std::is_trivially_copyable_v<StepInput>);
static_assert(std::is_trivially_copyable_v<StepOutput>);

}  // namespace vigil::firmware
