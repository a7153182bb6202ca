// Fuzz target: the CSV reader of the scenario tools (traces, ground truth).
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/text/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = vigil::text::parse_csv(vigil::fuzz::text(data, size), "fuzz.csv");
  if (r) {
    for (const auto& row : r->rows) {
      if (row.size() != r->columns.size())
        vigil::fuzz::property_failed("every row as wide as the header");
    }
    if (!r->columns.empty()) (void)r->numbers(0);
  }
  return 0;
}
