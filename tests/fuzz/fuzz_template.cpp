// Fuzz target: scenario templates ({{ expr }}, {{#for}}) and the expression language alone.
#include <cmath>
#include <cstdint>
#include <map>

#include "fuzz_support.hpp"
#include "vigil/program/template.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vigil;
  static const std::map<std::string, double> vars{
      {"speed_pct", 100.0}, {"part_mm", 120.0}, {"passes", 3.0}, {"x", 1.5}, {"n", 4.0}};
  const std::string t = fuzz::text(data, size);
  auto r = program::render_template(t, vars, "fuzz.prg");
  (void)r;
  if (size <= 4096) {
    auto v = program::evaluate(t, vars);
    if (v && !std::isfinite(*v)) fuzz::property_failed("evaluate returns finite values");
  }
  return 0;
}
