// The controller protocol's vocabulary, defined once for the firmware, the wire messages, the
// motion library and the watchdog: operating mode, move type, heartbeat supervision, stop
// reason, request kind and acknowledgement code, each with its one name table.
// The numbering is the wire's (common/wire/idl/vigil.idl carries these as octets).
#pragma once

#include <array>
#include <cstdint>

#include "vigil/protocol/enum_names.hpp"

namespace vigil::protocol {

/// Operating mode, from the pendant's key switch.
enum class Mode : std::uint8_t { Manual = 0, Auto = 1 };

/// Motion type of an AUTO instruction.
enum class MoveType : std::uint8_t { None = 0, Joint = 1, Linear = 2, Delay = 3 };

/// Heartbeat supervision state (docs/firmware.md has the curve).
enum class Supervision : std::uint8_t {
  Off = 0,      ///< disabled by config (virtual time without a heartbeat script)
  Waiting = 1,  ///< no heartbeat seen yet: motion held at zero speed
  Ok = 2,       ///< heartbeat age below the late threshold
  Late = 3,     ///< between late and lost: speed scaled down along the curve
  Lost = 4,     ///< past lost: controlled stop
};

/// Why the robot stopped or refuses to move (latched until cleared).
enum class StopReason : std::uint8_t {
  None = 0,
  EStopPendant = 1,    ///< e-stop pressed on the pendant
  EStopHost = 2,       ///< e-stop requested by the PC watchdog
  HeartbeatLost = 3,   ///< heartbeat older than the lost threshold
  NativeObstacle = 4,  ///< the controller's own tool-point check tripped
  JointLimit = 5,      ///< a joint would leave its software limits
  Unreachable = 6,     ///< a Cartesian target or straight line left the workspace
  ProgramError = 7,    ///< invalid instruction (e.g. outside limits) reached the queue head
};

/// What a PC message (Request, MotionInstruction, Heartbeat) or an Ack is about.
enum class RequestKind : std::uint8_t {
  Heartbeat = 0,
  MonitorSpeed = 1,
  EStop = 2,
  PendantFeedback = 3,
  Motion = 4,
};

/// The controller's answer to a PC request.
enum class AckCode : std::uint8_t {
  Accepted = 0,
  RejectedManualMode = 1,  ///< speed change refused in MANUAL, as on the real controller
  RejectedOutOfRange = 2,
  RejectedQueueFull = 3,
  RejectedEStopLatched = 4,
  RejectedInvalid = 5,
  RejectedStale = 6,       ///< sequence number not newer than the last one applied
  RejectedMalformed = 7,   ///< failed the link's validation (RejectReason, docs/link.md)
  RejectedJointLimit = 8,  ///< joint target outside q_min_rad..q_max_rad
  RejectedWorkspace = 9,   ///< Cartesian target outside the arm's reach sphere
};

template <>
struct EnumTable<Mode> {
  static constexpr const char* kWhat = "mode";
  static constexpr std::array<EnumName<Mode>, 2> kNames{{
      {Mode::Manual, "manual"},
      {Mode::Auto, "auto"},
  }};
};

template <>
struct EnumTable<MoveType> {
  static constexpr const char* kWhat = "move type";
  static constexpr std::array<EnumName<MoveType>, 4> kNames{{
      {MoveType::None, "none"},
      {MoveType::Joint, "joint"},
      {MoveType::Linear, "linear"},
      {MoveType::Delay, "delay"},
  }};
};

template <>
struct EnumTable<Supervision> {
  static constexpr const char* kWhat = "supervision";
  static constexpr std::array<EnumName<Supervision>, 5> kNames{{
      {Supervision::Off, "off"},
      {Supervision::Waiting, "waiting"},
      {Supervision::Ok, "ok"},
      {Supervision::Late, "late"},
      {Supervision::Lost, "lost"},
  }};
};

template <>
struct EnumTable<StopReason> {
  static constexpr const char* kWhat = "stop reason";
  static constexpr std::array<EnumName<StopReason>, 8> kNames{{
      {StopReason::None, "none"},
      {StopReason::EStopPendant, "estop_pendant"},
      {StopReason::EStopHost, "estop_host"},
      {StopReason::HeartbeatLost, "heartbeat_lost"},
      {StopReason::NativeObstacle, "native_obstacle"},
      {StopReason::JointLimit, "joint_limit"},
      {StopReason::Unreachable, "unreachable"},
      {StopReason::ProgramError, "program_error"},
  }};
};

template <>
struct EnumTable<RequestKind> {
  static constexpr const char* kWhat = "request kind";
  static constexpr std::array<EnumName<RequestKind>, 5> kNames{{
      {RequestKind::Heartbeat, "heartbeat"},
      {RequestKind::MonitorSpeed, "monitor_speed"},
      {RequestKind::EStop, "estop"},
      {RequestKind::PendantFeedback, "pendant_feedback"},
      {RequestKind::Motion, "motion"},
  }};
};

template <>
struct EnumTable<AckCode> {
  static constexpr const char* kWhat = "ack code";
  static constexpr std::array<EnumName<AckCode>, 10> kNames{{
      {AckCode::Accepted, "accepted"},
      {AckCode::RejectedManualMode, "rejected_manual_mode"},
      {AckCode::RejectedOutOfRange, "rejected_out_of_range"},
      {AckCode::RejectedQueueFull, "rejected_queue_full"},
      {AckCode::RejectedEStopLatched, "rejected_estop_latched"},
      {AckCode::RejectedInvalid, "rejected_invalid"},
      {AckCode::RejectedStale, "rejected_stale"},
      {AckCode::RejectedMalformed, "rejected_malformed"},
      {AckCode::RejectedJointLimit, "rejected_joint_limit"},
      {AckCode::RejectedWorkspace, "rejected_workspace"},
  }};
};

static_assert(numbered_in_order<Mode>() && numbered_in_order<MoveType>() &&
              numbered_in_order<Supervision>() && numbered_in_order<StopReason>() &&
              numbered_in_order<RequestKind>() && numbered_in_order<AckCode>());

}  // namespace vigil::protocol
