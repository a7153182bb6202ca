// Fuzz target: pendant scripts (docs/formats/pendant.md) for a 7-joint cell.
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/sim/pendant.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = vigil::sim::parse_pendant_text(vigil::fuzz::text(data, size), "fuzz.pnd", 7);
  (void)r;
  return 0;
}
