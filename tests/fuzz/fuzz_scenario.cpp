// Fuzz target: scenario files (docs/formats/scenario.md), as if in the reference scenarios
// folder (relative program/pendant paths resolve there).
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file =
      vigil::cell::reference_cell_dir() / "scenarios" / "fuzz.yaml";
  auto r = vigil::scenario::parse_scenario_text(vigil::fuzz::text(data, size), file);
  (void)r;
  return 0;
}
