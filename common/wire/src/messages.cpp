// Names of the wire enumerations (the same words as the firmware's to_string where they overlap).
#include "vigil/wire/messages.hpp"

namespace vigil::wire {

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::Manual: return "manual";
    case Mode::Auto: return "auto";
  }
  return "invalid";
}
const char* to_string(MoveType t) noexcept {
  switch (t) {
    case MoveType::None: return "none";
    case MoveType::Joint: return "joint";
    case MoveType::Linear: return "linear";
    case MoveType::Delay: return "delay";
  }
  return "invalid";
}
const char* to_string(Supervision s) noexcept {
  switch (s) {
    case Supervision::Off: return "off";
    case Supervision::Waiting: return "waiting";
    case Supervision::Ok: return "ok";
    case Supervision::Late: return "late";
    case Supervision::Lost: return "lost";
  }
  return "invalid";
}
const char* to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::EStopPendant: return "estop_pendant";
    case StopReason::EStopHost: return "estop_host";
    case StopReason::HeartbeatLost: return "heartbeat_lost";
    case StopReason::NativeObstacle: return "native_obstacle";
    case StopReason::JointLimit: return "joint_limit";
    case StopReason::Unreachable: return "unreachable";
    case StopReason::ProgramError: return "program_error";
  }
  return "invalid";
}
const char* to_string(RequestKind k) noexcept {
  switch (k) {
    case RequestKind::Heartbeat: return "heartbeat";
    case RequestKind::MonitorSpeed: return "monitor_speed";
    case RequestKind::EStop: return "estop";
    case RequestKind::PendantFeedback: return "pendant_feedback";
    case RequestKind::Motion: return "motion";
  }
  return "invalid";
}
const char* to_string(AckCode c) noexcept {
  switch (c) {
    case AckCode::Accepted: return "accepted";
    case AckCode::RejectedManualMode: return "rejected_manual_mode";
    case AckCode::RejectedOutOfRange: return "rejected_out_of_range";
    case AckCode::RejectedQueueFull: return "rejected_queue_full";
    case AckCode::RejectedEStopLatched: return "rejected_estop_latched";
    case AckCode::RejectedInvalid: return "rejected_invalid";
    case AckCode::RejectedStale: return "rejected_stale";
    case AckCode::RejectedMalformed: return "rejected_malformed";
    case AckCode::RejectedJointLimit: return "rejected_joint_limit";
    case AckCode::RejectedWorkspace: return "rejected_workspace";
  }
  return "invalid";
}
const char* to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::None: return "none";
    case RejectReason::NonFinite: return "non_finite";
    case RejectReason::UnknownEnum: return "unknown_enum";
    case RejectReason::BadCount: return "bad_count";
    case RejectReason::OutOfRange: return "out_of_range";
    case RejectReason::TimeImplausible: return "time_implausible";
    case RejectReason::SequenceJump: return "sequence_jump";
    case RejectReason::JointLimit: return "joint_limit";
    case RejectReason::Workspace: return "workspace";
  }
  return "invalid";
}

const char* to_string(DiagDecision d) noexcept {
  switch (d) {
    case DiagDecision::None: return "none";
    case DiagDecision::Beep: return "beep";
    case DiagDecision::Slow: return "slow";
    case DiagDecision::EStop: return "estop";
  }
  return "invalid";
}

}  // namespace vigil::wire
