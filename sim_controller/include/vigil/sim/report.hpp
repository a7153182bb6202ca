// JSON run report (docs/reports/controller-report.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "vigil/core/result.hpp"
#include "vigil/sim/loop.hpp"

namespace vigil::sim {

class GroundTruth;

/// Facts about the run that the loop does not know.
struct RunInfo {
  bool virtual_time = false;
  double period_ms = 16.0;
  std::string heartbeat_supervision = "off";  ///< "on" or "off"
  std::string heartbeat_source;               ///< e.g. "script FILE", "dds", "none"
  std::string program;                        ///< program file ("" when none)
  std::string pendant;                        ///< pendant file ("" when none)
  std::string params;                         ///< parameter file the run used
  /// The native obstacles in force (name, kind, centre/size in mm), so a run shows that no
  /// safety setting vanished; JSON array text, "" = not given.
  std::string native_obstacles_json;
  std::size_t program_instructions = 0;
  RtSetup rt;
  std::int64_t heap_allocations_after_init = -1;  ///< -1: counting hook not linked
  std::uint64_t trace_dropped = 0;
  std::uint64_t trace_written = 0;
  double wall_s = 0.0;
  std::string link_json;  ///< the link's own report section ("link"), JSON object text; "" = none
  /// Ground truth of the run (contacts, minimum clearance and pair); null: not computed.
  const GroundTruth* ground_truth = nullptr;
  std::string cell_dir;          ///< the cell folder loaded
  std::string cell_fingerprint;  ///< its fingerprint, 64 hex digits (docs/cell.md)
};

/// Builds the report as JSON text (pretty-printed).
std::string report_json(const RunStats& stats, const RunInfo& info);
enum class ReportError : std::uint8_t {
  CannotOpen,   ///< the report file cannot be created
  WriteFailed,  ///< writing or closing it failed (disk full, ...)
};
[[nodiscard]] const char* to_string(ReportError e) noexcept;

/// Writes it; the error names the file.
[[nodiscard]] Status<Error<ReportError>> write_report(const std::filesystem::path& file,
                                                      const RunStats& stats, const RunInfo& info);

}  // namespace vigil::sim
