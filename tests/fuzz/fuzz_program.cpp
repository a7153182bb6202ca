// Fuzz target: V+-like programs (docs/formats/program.md) against the reference arm.
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/program/program.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vigil;
  static const program::ProgramContext ctx = [] {
    const cell::CellModel& c = fuzz::reference_cell();
    program::ProgramContext x;
    x.arm = &c.arm;
    x.dof = c.tree.dof;
    x.table_q_index = c.table_q_index;
    for (std::size_t j = 0; j < kArmJoints; ++j) {
      x.q_min_rad[j] = c.arm.q_min[j];
      x.q_max_rad[j] = c.arm.q_max[j];
    }
    for (const auto& tj : c.tree.joints) {
      if (tj.q_index >= static_cast<int>(kArmJoints) &&
          static_cast<std::size_t>(tj.q_index) < kMaxJoints) {
        x.q_min_rad[static_cast<std::size_t>(tj.q_index)] = tj.lower;
        x.q_max_rad[static_cast<std::size_t>(tj.q_index)] = tj.upper;
      }
    }
    x.initial_q_rad = c.home;
    x.max_instructions = kMaxProgramLength;
    return x;
  }();
  auto p = program::parse_program_text(fuzz::text(data, size), "fuzz.prg", ctx);
  if (p && p->moves.size() > kMaxProgramLength)
    fuzz::property_failed("program within kMaxProgramLength");
  return 0;
}
