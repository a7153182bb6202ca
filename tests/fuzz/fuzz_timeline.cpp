// Fuzz target: link-impairment timelines (docs/link.md).
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/impairment/impairment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vigil::wire::ImpairmentPlan plan;
  auto st = vigil::wire::parse_timeline(plan, vigil::fuzz::text(data, size), "fuzz.timeline");
  if (st && plan.timeline.size() > vigil::kMaxLinkTimelineEntries) {
    vigil::fuzz::property_failed("timeline within kMaxLinkTimelineEntries");
  }
  return 0;
}
