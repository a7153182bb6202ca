// Fuzz target: heartbeat scripts (.hb, docs/formats/pendant.md).
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/sim/heartbeat_script.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = vigil::sim::parse_heartbeat_script_text(vigil::fuzz::text(data, size), "fuzz.hb");
  (void)r;
  return 0;
}
