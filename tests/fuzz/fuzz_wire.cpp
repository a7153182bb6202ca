// Fuzz target: the wire decoders of every received message type (common/wire codec).
// Byte 0 picks the type (RobotState and Ack reach the watchdog; Heartbeat, Request and
// MotionInstruction reach the controller; 0xFF: Diagnostics, which reach vigil-view); the rest
// fills the idlc C sample. Cyclone's CDR normalizer refuses booleans other than 0 and 1 before a
// sample is delivered, so those bytes are reduced to 0/1 here. Property: what decode accepts,
// encode gives back, and decoding that again gives the same sample byte for byte.
#include <cstdint>
#include <cstring>

#include "fuzz_support.hpp"
#include "vigil/wire/codec.hpp"

namespace {

void fix_bool(bool& b) {
  unsigned char raw = 0;
  std::memcpy(&raw, &b, 1);
  raw &= 1u;
  std::memcpy(&b, &raw, 1);
}

void fix_move(vigil_wire_Move& m) { fix_bool(m.cartesian_target); }

void fix(vigil_wire_RobotState& s) {
  fix_bool(s.estop_latched);
  fix_bool(s.moving);
  fix_bool(s.motion_stopping);
  fix_bool(s.program_idle);
  fix_move(s.motion_spec);
  fix_move(s.motion_next);
}
void fix(vigil_wire_Heartbeat& h) { fix_bool(h.estop_wanted); }
void fix(vigil_wire_Request&) {}
void fix(vigil_wire_MotionInstruction& m) { fix_move(m.move); }
void fix(vigil_wire_Ack&) {}
void fix(vigil_wire_Diagnostics& d) {
  fix_bool(d.set_speed);
  fix_bool(d.query_ok);
}

template <typename C, typename M>
void round_trip(const std::uint8_t* data, std::size_t size) {
  C in;
  std::memset(&in, 0, sizeof in);
  std::memcpy(&in, data, size < sizeof in ? size : sizeof in);
  fix(in);
  M msg{};
  if (!vigil::wire::decode(in, msg)) return;
  C once, twice;
  std::memset(&once, 0, sizeof once);
  std::memset(&twice, 0, sizeof twice);
  vigil::wire::encode(msg, once);
  M again{};
  if (!vigil::wire::decode(once, again)) vigil::fuzz::property_failed("an encoded message decodes");
  vigil::wire::encode(again, twice);
  if (std::memcmp(&once, &twice, sizeof once) != 0)
    vigil::fuzz::property_failed("decode(encode(m)) == m");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vigil::wire;
  if (size < 1) return 0;
  // 0xFF: Diagnostics (the viewers' topic); every other byte keeps its old meaning (corpus).
  const std::uint8_t type = data[0] == 0xFF ? 5 : data[0] % 5;
  ++data;
  --size;
  switch (type) {
    case 0:
      round_trip<vigil_wire_RobotState, RobotState>(data, size);
      break;
    case 1:
      round_trip<vigil_wire_Heartbeat, Heartbeat>(data, size);
      break;
    case 2:
      round_trip<vigil_wire_Request, Request>(data, size);
      break;
    case 3:
      round_trip<vigil_wire_MotionInstruction, MotionInstruction>(data, size);
      break;
    case 4:
      round_trip<vigil_wire_Ack, Ack>(data, size);
      break;
    default:
      round_trip<vigil_wire_Diagnostics, Diagnostics>(data, size);
      break;
  }
  return 0;
}
