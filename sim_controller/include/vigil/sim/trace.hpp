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
#include "vigil/protocol/robot_state.hpp"

namespace vigil::sim {

/// What one trace line holds: the cycle's state sample as the firmware publishes it, and the
/// trace's own columns beside it.
struct TraceRecord {
  protocol::RobotState state{};
  std::uint8_t dof = 7;  ///< joint columns (the loop's dof, at most kMaxJoints)
  firmware::JogMode jog_mode = firmware::JogMode::None;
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
