// The messages between vigil-controller and vigil-watchdog, as C++ values (decoded from the IDL
// types in common/wire/idl/vigil.idl). Trivially copyable, fixed size: no sample allocates.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "vigil/core/limits.hpp"
#include "vigil/core/types.hpp"
#include "vigil/protocol/move.hpp"
#include "vigil/protocol/robot_state.hpp"
#include "vigil/protocol/vocabulary.hpp"

namespace vigil::wire {

// The controller's vocabulary, defined once in common/protocol for both ends.
using protocol::AckCode;
using protocol::Mode;
using protocol::MoveType;
using protocol::RequestKind;
using protocol::StopReason;
using protocol::Supervision;
using protocol::to_string;
inline constexpr std::uint8_t kAckCodeMax =
    static_cast<std::uint8_t>(protocol::kEnumCount<AckCode> - 1);

/// Why a received sample was rejected before use (both endpoints count each reason).
enum class RejectReason : std::uint8_t {
  None = 0,
  NonFinite = 1,        ///< NaN or infinity in a number
  UnknownEnum = 2,      ///< kind, mode, move type, supervision, stop reason or code unknown
  BadCount = 3,         ///< dof outside 1..kMaxJoints
  OutOfRange = 4,       ///< a number outside its documented plausible range
  TimeImplausible = 5,  ///< negative or implausibly large time or duration
  SequenceJump = 6,     ///< sequence step larger than kMaxSequenceStep
  JointLimit = 7,       ///< (controller) joint target outside the joint limits
  Workspace = 8,        ///< (controller) Cartesian target outside the reach sphere
};
inline constexpr std::size_t kRejectReasons = 9;
const char* to_string(RejectReason r) noexcept;

/// Result of decode(): None means the sample is valid and was written out.
struct [[nodiscard]] DecodeStatus {
  RejectReason reason = RejectReason::None;
  explicit operator bool() const noexcept { return reason == RejectReason::None; }
};

/// Plausibility bounds every decoder applies (docs/link.md, "Validation").
inline constexpr Scalar kMaxAbsJointRad = 100.0;               ///< a joint angle (table included)
inline constexpr Scalar kMaxAbsJointSpeedRadS = 100.0;         ///< a joint speed
inline constexpr Scalar kMaxAbsPositionM = 10.0;               ///< a Cartesian coordinate, world
inline constexpr Scalar kMaxDelayS = 3600.0;                   ///< a DELAY instruction
inline constexpr std::int64_t kMaxHoldNs = 3'600'000'000'000;  ///< the PC's hold of a state (1 h)

/// A move as the program or the PC gives it (the one definition, vigil/protocol/move.hpp).
using Move = protocol::Move;

/// The controller's state sample (the one definition, vigil/protocol/robot_state.hpp).
using MotionState = protocol::MotionState;
using RobotState = protocol::RobotState;

/// PC -> controller, at the state rate. Topic "vigil_heartbeat".
struct Heartbeat {
  std::uint32_t seq = 0;             ///< +1 per heartbeat, from 1
  std::int64_t send_time_ns = 0;     ///< PC CLOCK_MONOTONIC
  std::uint32_t last_state_seq = 0;  ///< newest state the PC has taken (0 = none)
  /// Controller time stamp (RobotState::controller_time_ns) of that state, echoed, and how
  /// long the PC held it before this heartbeat: the controller measures the age of the PC's
  /// picture in its own clock, so no clock synchronisation is needed between two machines.
  std::int64_t echo_state_time_ns = 0;
  std::int64_t pc_hold_ns = 0;
  /// The watchdog's current decision, each part with the seq of the request of that kind
  /// that carried it (0 = none yet): any heartbeat that gets through carries it.
  bool estop_wanted = false;
  std::uint32_t estop_request_seq = 0;
  Scalar monitor_speed_target_pct = 100.0;  ///< 0..100
  std::uint32_t monitor_speed_request_seq = 0;
  std::uint8_t beep_level = 0;  ///< 0..10
  std::uint16_t message_code = 0;
  std::uint32_t feedback_request_seq = 0;
};

/// PC -> controller requests. Topic "vigil_request" (reliable).
struct Request {
  RequestKind kind = RequestKind::MonitorSpeed;  ///< MonitorSpeed, EStop or PendantFeedback
  std::uint32_t seq = 0;                         ///< per-kind sequence, +1 per request
  std::int64_t send_time_ns = 0;
  Scalar monitor_speed_pct = 100.0;
  std::uint8_t beep_level = 0;  ///< 0 silent .. 10 continuous
  std::uint16_t message_code = 0;
};

/// PC -> controller motion instruction (AUTO). Topic "vigil_motion" (reliable).
struct MotionInstruction {
  std::uint32_t seq = 0;
  std::int64_t send_time_ns = 0;
  Move move{};
};

/// Controller -> PC. Topic "vigil_ack" (reliable).
struct Ack {
  RequestKind kind = RequestKind::MonitorSpeed;
  std::uint32_t seq = 0;
  AckCode code = AckCode::Accepted;
  std::int64_t controller_time_ns = 0;
};

/// What a watchdog decided on one sample, for the diagnostics topic.
enum class DiagDecision : std::uint8_t { None = 0, Beep = 1, Slow = 2, EStop = 3 };
const char* to_string(DiagDecision d) noexcept;
/// Same numbering as watchdog::Cause (the watchdog static_asserts it).
inline constexpr std::uint8_t kDiagCauseMax = 5;

/// One pair on a diagnostics sample (index -1: none; clearances NaN: not known).
struct DiagPair {
  std::int16_t index = -1;                  ///< into the watchdog's pair list
  std::array<char, kDiagPairChars> name{};  ///< NUL-terminated
  Scalar now_m = 0.0;                       ///< clearance at the sample's pose, m
  Scalar predicted_m = 0.0;                 ///< smallest predicted along the horizon, m
  Scalar d_low_m = 0.0;
  Scalar d_high_m = 0.0;
};

/// Watchdog -> viewers, after the decision of each state sample. Topic "vigil_diagnostics".
struct Diagnostics {
  std::uint32_t state_seq = 0;  ///< RobotState::seq of the sample
  std::uint64_t cycle = 0;
  std::int64_t publish_time_ns = 0;  ///< watchdog CLOCK_MONOTONIC
  Mode mode = Mode::Auto;
  std::uint8_t dof = 7;
  std::uint16_t path_count = 0;  ///< valid path points (the first is now)
  std::array<std::array<Scalar, 3>, kMaxPathPoints> path_tool_m{};  ///< tool point, world, m
  std::array<JointArray, kMaxPathPoints> path_q_rad{};
  Scalar horizon_s = 0.0;  ///< stop horizon, s
  Scalar reaction_s = 0.0;
  std::uint16_t queries = 0;
  DiagPair worst{};    ///< behind the decision (cause, else beep)
  DiagPair closest{};  ///< nearest its d_low now
  DiagDecision decision = DiagDecision::None;
  std::uint8_t beep_level = 0;
  bool set_speed = false;
  Scalar speed_target_pct = 100.0;
  std::uint8_t cause = 0;  ///< watchdog::Cause
  bool query_ok = true;
};

static_assert(std::is_trivially_copyable_v<Diagnostics>);
static_assert(std::is_trivially_copyable_v<RobotState>);
static_assert(std::is_trivially_copyable_v<Heartbeat>);
static_assert(std::is_trivially_copyable_v<Request>);
static_assert(std::is_trivially_copyable_v<MotionInstruction>);
static_assert(std::is_trivially_copyable_v<Ack>);

}  // namespace vigil::wire
