// Names of the wire-only enumerations (the protocol vocabulary's are in
// vigil/protocol/vocabulary.hpp).
#include "vigil/wire/messages.hpp"

namespace vigil::wire {

const char* to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::None:
      return "none";
    case RejectReason::NonFinite:
      return "non_finite";
    case RejectReason::UnknownEnum:
      return "unknown_enum";
    case RejectReason::BadCount:
      return "bad_count";
    case RejectReason::OutOfRange:
      return "out_of_range";
    case RejectReason::TimeImplausible:
      return "time_implausible";
    case RejectReason::SequenceJump:
      return "sequence_jump";
    case RejectReason::JointLimit:
      return "joint_limit";
    case RejectReason::Workspace:
      return "workspace";
  }
  return "invalid";
}

const char* to_string(DiagDecision d) noexcept {
  switch (d) {
    case DiagDecision::None:
      return "none";
    case DiagDecision::Beep:
      return "beep";
    case DiagDecision::Slow:
      return "slow";
    case DiagDecision::EStop:
      return "estop";
  }
  return "invalid";
}

}  // namespace vigil::wire
