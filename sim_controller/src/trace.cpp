// CSV trace: SPSC ring filled by the loop, drained and formatted by a writer thread.
#include "vigil/sim/trace.hpp"

#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstring>

namespace vigil::sim {

TraceRecord make_trace_record(const firmware::StepOutput& o, std::size_t dof) noexcept {
  TraceRecord r;
  r.state = o.published();
  r.dof = static_cast<std::uint8_t>(dof > kMaxJoints ? kMaxJoints : dof);
  r.jog_mode = o.jog_mode;
  return r;
}

std::string trace_header(std::size_t dof) {
  std::string h = "cycle,time_s";
  for (std::size_t j = 0; j < dof; ++j) h += ",q" + std::to_string(j + 1) + "_deg";
  for (std::size_t j = 0; j < dof; ++j) h += ",q" + std::to_string(j + 1) + "_cmd_deg";
  h += ",tool_x_mm,tool_y_mm,tool_z_mm,tool_qw,tool_qx,tool_qy,tool_qz,mode,estop,moving,"
       "monitor_cmd_pct,monitor_eff_pct,heartbeat_scale,heartbeat_age_ms,supervision,"
       "motion_type,motion_id,progress,jog_mode,stop_reason,fault_code,beep_level,message_code,"
       "instructions_done,true_clearance_mm,echo_age_ms,echo_supervision\n";
  return h;
}

namespace {
const char* mode_name(firmware::Mode m) { return m == firmware::Mode::Manual ? "MANUAL" : "AUTO"; }
const char* jog_name(firmware::JogMode j) {
  switch (j) {
    case firmware::JogMode::None:
      return "none";
    case firmware::JogMode::Joint:
      return "joint";
    case firmware::JogMode::World:
      return "world";
    case firmware::JogMode::Tool:
      return "tool";
  }
  return "?";
}
}  // namespace

int format_trace_line(const TraceRecord& r, char* buf, std::size_t size) noexcept {
  const protocol::RobotState& s = r.state;
  std::size_t n = 0;
  auto put = [&](int w) {
    if (w > 0) n += static_cast<std::size_t>(w);
    if (n > size) n = size;
  };
  put(std::snprintf(buf, size, "%" PRIu64 ",%.3f", s.cycle,
                    static_cast<double>(s.controller_time_ns) * 1e-9));
  for (std::size_t j = 0; j < r.dof; ++j)
    put(std::snprintf(buf + n, size - n, ",%.6f", rad2deg(s.q_meas_rad[j])));
  for (std::size_t j = 0; j < r.dof; ++j)
    put(std::snprintf(buf + n, size - n, ",%.6f", rad2deg(s.q_cmd_rad[j])));
  put(std::snprintf(buf + n, size - n, ",%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.6f", s.tool_p_m[0] * 1e3,
                    s.tool_p_m[1] * 1e3, s.tool_p_m[2] * 1e3, s.tool_quat_wxyz[0],
                    s.tool_quat_wxyz[1], s.tool_quat_wxyz[2], s.tool_quat_wxyz[3]));
  put(std::snprintf(
      buf + n, size - n, ",%s,%d,%d,%.3f,%.3f,%.4f,%.3f,%s,%s,%u,%.5f,%s,%s,%u,%u,%u,%u",
      mode_name(s.mode), s.estop_latched ? 1 : 0, s.moving ? 1 : 0, s.monitor_speed_cmd_pct,
      s.monitor_speed_eff_pct, s.heartbeat_scale, static_cast<double>(s.heartbeat_age_ns) * 1e-6,
      to_string(s.supervision), to_string(s.motion.spec.type), s.motion.spec.id, s.motion.path_s,
      jog_name(r.jog_mode), to_string(s.stop_reason), static_cast<unsigned>(s.fault_code),
      static_cast<unsigned>(s.beep_level), static_cast<unsigned>(s.message_code),
      s.instructions_done));
  // Ground truth: empty cell when the emulator runs without it.
  if (std::isfinite(r.true_clearance_mm))
    put(std::snprintf(buf + n, size - n, ",%.3f", r.true_clearance_mm));
  else
    put(std::snprintf(buf + n, size - n, ","));
  put(std::snprintf(buf + n, size - n, ",%.3f,%s\n", static_cast<double>(s.echo_age_ns) * 1e-6,
                    to_string(s.echo_supervision)));
  return static_cast<int>(n);
}

Result<std::unique_ptr<TraceWriter>, Error<TraceError>> TraceWriter::open(
    const std::filesystem::path& file, std::size_t dof, bool blocking_when_full,
    std::size_t capacity) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f)
    return Error<TraceError>{
        TraceError::CannotOpen,
        file.string() + ": cannot open trace file for writing: " + std::strerror(errno)};
  std::unique_ptr<TraceWriter> w(new TraceWriter(f, capacity, blocking_when_full));
  const std::string h = trace_header(dof);
  std::fwrite(h.data(), 1, h.size(), f);
  w->thread_ = std::thread([p = w.get()] { p->run(); });
  return w;
}

TraceWriter::TraceWriter(std::FILE* f, std::size_t capacity, bool blocking)
    : file_(f), ring_(capacity < 2 ? 2 : capacity), file_buffer_(1 << 20), blocking_(blocking) {
  std::setvbuf(file_, file_buffer_.data(), _IOFBF, file_buffer_.size());
}

TraceWriter::~TraceWriter() { close(); }

void TraceWriter::push(const TraceRecord& r) noexcept {
  const std::uint64_t h = head_.load(std::memory_order_relaxed);
  while (h - tail_.load(std::memory_order_acquire) >= ring_.size()) {
    if (!blocking_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    std::this_thread::yield();  // virtual time only: waiting costs nothing but wall time
  }
  ring_[h % ring_.size()] = r;
  head_.store(h + 1, std::memory_order_release);
}

void TraceWriter::run() {
  char line[2048];
  while (true) {
    const std::uint64_t t = tail_.load(std::memory_order_relaxed);
    const std::uint64_t h = head_.load(std::memory_order_acquire);
    if (t == h) {
      if (stop_.load(std::memory_order_acquire) && head_.load(std::memory_order_acquire) == t)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    for (std::uint64_t i = t; i < h; ++i) {
      const int n = format_trace_line(ring_[i % ring_.size()], line, sizeof line);
      std::fwrite(line, 1, static_cast<std::size_t>(n), file_);
      tail_.store(i + 1, std::memory_order_release);
    }
    written_.fetch_add(h - t, std::memory_order_relaxed);
  }
}

void TraceWriter::close() {
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    thread_.join();
  }
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace vigil::sim
