// Readable names of the firmware-only enums (the protocol vocabulary's are in
// vigil/protocol/vocabulary.hpp).
#include "vigil/firmware/types.hpp"

namespace vigil::firmware {

const char* to_string(ProgramState s) noexcept {
  switch (s) {
    case ProgramState::None:
      return "none";
    case ProgramState::Ready:
      return "ready";
    case ProgramState::Running:
      return "running";
    case ProgramState::Completed:
      return "completed";
    case ProgramState::Aborted:
      return "aborted";
  }
  return "unknown";
}

}  // namespace vigil::firmware
