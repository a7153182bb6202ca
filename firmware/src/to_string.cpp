// Readable names of the firmware enums (for reports, traces and test messages).
#include "vigil/firmware/types.hpp"

namespace vigil::firmware {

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
  return "unknown";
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
  return "unknown";
}

const char* to_string(ProgramState s) noexcept {
  switch (s) {
    case ProgramState::None: return "none";
    case ProgramState::Ready: return "ready";
    case ProgramState::Running: return "running";
    case ProgramState::Completed: return "completed";
    case ProgramState::Aborted: return "aborted";
  }
  return "unknown";
}

const char* to_string(Supervision s) noexcept {
  switch (s) {
    case Supervision::Off: return "off";
    case Supervision::Waiting: return "waiting";
    case Supervision::Ok: return "ok";
    case Supervision::Late: return "late";
    case Supervision::Lost: return "lost";
  }
  return "unknown";
}

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::Manual: return "manual";
    case Mode::Auto: return "auto";
  }
  return "unknown";
}

}  // namespace vigil::firmware
