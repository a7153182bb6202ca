// Per-cycle CSV trace, written by a background thread from a preallocated SPSC ring.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/firmware/types.hpp"

namespace vigil::sim {

/// What one trace line holds (a copy of the interesting parts of StepOutput).
struct TraceRecord {
  std::uint64_t cycle = 0;
  std::int64_t time_ns = 0;
  std::uint8_t dof = 7;
  JointArray q_meas_rad{};
  JointArray q_cmd_rad{};
  std::array<Scalar, 3> tool_p_m{};
  std::array<Scalar, 4> tool_quat_wxyz{};
  firmware::Mode mode = firmware::Mode::Auto;
  bool estop_latched = false;
  bool moving = false;
  Scalar monitor_speed_cmd_pct = 0.0;
  Scalar monitor_speed_eff_pct = 0.0;
  Scalar heartbeat_scale = 1.0;
  std::int64_t heartbeat_age_ns = 0;
  std::int64_t echo_age_ns = 0;
  firmware::Supervision echo_supervision = firmware::Supervision::Off;
  firmware::Supervision supervision = firmware::Supervision::Off;
  firmware::MoveType motion_type = firmware::MoveType::None;
  std::uint32_t motion_id = 0;
  Scalar progress = 0.0;  ///< the move's path parameter 0..1 (CurrentMotion::path_s)
  firmware::JogMode jog_mode = firmware::JogMode::None;
  firmware::StopReason stop_reason = firmware::StopReason::None;
  std::uint16_t fault_code = 0;
  std::uint8_t beep_level = 0;
  std::uint16_t message_code = 0;
  std::uint32_t instructions_done = 0;
  /// Ground truth (sim::GroundTruth), mm; NaN when the emulator runs without it.
  double true_clearance_mm = std::numeric_limits<double>::quiet_NaN();
};

TraceRecord make_trace_record(const firmware::StepOutput& out, std::size_t dof) noexcept;
/// CSV header line and one formatted line (deterministic formatting), newline included.
std::string trace_header(std::size_t dof);
int format_trace_line(const TraceRecord& r, char* buf, std::size_t size) noexcept;

enum class TraceError : std::uint8_t { CannotOpen };

/// Single producer (the loop), single consumer (the writer thread).
class TraceWriter {
 public:
  /// blocking_when_full: virtual time waits for the writer (nothing lost, determinism kept);
  /// real time drops the record and counts it (the loop never waits).
  static Result<std::unique_ptr<TraceWriter>, Error<TraceError>> open(
      const std::filesystem::path& file, std::size_t dof, bool blocking_when_full,
      std::size_t capacity = 8192);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  /// Real-time safe in non-blocking mode: no allocation, no system call.
  void push(const TraceRecord& r) noexcept;
  /// Drains the ring, stops the thread and closes the file.
  void close();
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(); }
  [[nodiscard]] std::uint64_t written() const noexcept { return written_.load(); }

 private:
  TraceWriter(std::FILE* f, std::size_t capacity, bool blocking);
  void run();

  std::FILE* file_;
  std::vector<TraceRecord> ring_;
  std::vector<char> file_buffer_;
  bool blocking_;
  std::atomic<std::uint64_t> head_{0};  ///< next slot the producer writes
  std::atomic<std::uint64_t> tail_{0};  ///< next slot the consumer reads
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> written_{0};
  std::thread thread_;
};

}  // namespace vigil::sim
