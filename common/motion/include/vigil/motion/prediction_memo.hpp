// predict() with a memory of its last run: a prediction that starts from a state the last run
// passed through reuses that run's cycles instead of stepping them again (the watchdog, issue 15).
#pragma once

#include <array>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "vigil/motion/move.hpp"

namespace vigil::motion {

/// True when two states are equal bit for bit, field by field (padding ignored). step() is a
/// pure function of the state, the speed scale and dt, so equal states step to equal states.
[[nodiscard]] bool same_state(const MoveState& a, const MoveState& b) noexcept;
[[nodiscard]] bool same_speed(const SpeedState& a, const SpeedState& b) noexcept;

/// predict() that remembers the states after every cycle of its last run (up to Capacity
/// cycles). When a later call starts from one of them (same arm and dt), the samples after it
/// are copied and only the cycles beyond the remembered run are stepped: the result is what
/// predict() returns, by construction. The firmware publishes its state every cycle and the
/// watchdog samples every second cycle, so consecutive predictions mostly overlap.
/// No heap; one memo per prediction stream (the current move, the next move).
template <std::size_t Capacity>
class PredictionMemo {
 public:
  std::size_t predict(const MoveState& state, const SpeedState& speed,
                      const kinematics::ArmKinematics& arm, Scalar dt_s, PredictedSample* out,
                      std::size_t n) noexcept {
    if (out == nullptr) return 0;
    std::size_t m = find(state, speed, arm, dt_s);
    if (m == kNone) {
      arm_ = &arm;
      dt_s_ = dt_s;
      run_[0] = Entry{state, speed, StepStatus::Moving};
      count_ = 1;
      m = 0;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (m + 1 + i < count_) {
        ++reused_;
      } else if (!extend(arm, dt_s, m)) {
        return fallback(out, i, n, arm, dt_s, m);
      }
      const Entry& e = run_[m + 1 + i];
      out[i] = PredictedSample{e.move.q_rad, e.move.s, e.move.sd, e.status};
      if (e.status != StepStatus::Moving) return i + 1;
    }
    return n;
  }

  /// Cycles copied from a remembered run / stepped anew, since construction.
  [[nodiscard]] std::size_t reused() const noexcept { return reused_; }
  [[nodiscard]] std::size_t stepped() const noexcept { return stepped_; }

 private:
  struct Entry {
    MoveState move;
    SpeedState speed;
    StepStatus status = StepStatus::Moving;
  };
  static constexpr std::size_t kNone = Capacity + 1;

  std::size_t find(const MoveState& state, const SpeedState& speed,
                   const kinematics::ArmKinematics& arm, Scalar dt_s) noexcept {
    if (arm_ != &arm || !(dt_s_ == dt_s)) return kNone;
    for (std::size_t k = 0; k < count_; ++k) {
      if (run_[k].status == StepStatus::Moving && same_state(run_[k].move, state) &&
          same_speed(run_[k].speed, speed)) {
        return k;
      }
    }
    return kNone;
  }

  // One more cycle at the end of the remembered run; when full, the entries before `m` (the
  // start of this call) are dropped first. False when no room is left even so.
  bool extend(const kinematics::ArmKinematics& arm, Scalar dt_s, std::size_t& m) noexcept {
    if (count_ == run_.size()) {
      if (m == 0) return false;
      std::copy(run_.begin() + static_cast<std::ptrdiff_t>(m), run_.begin() + count_, run_.begin());
      count_ -= m;
      m = 0;
    }
    Entry e = run_[count_ - 1];
    e.speed.step(dt_s);
    e.status = step(e.move, arm, e.speed.scale(), dt_s);
    run_[count_++] = e;
    ++stepped_;
    return true;
  }

  // Beyond Capacity cycles: the plain predict() from the last remembered state.
  std::size_t fallback(PredictedSample* out, std::size_t i, std::size_t n,
                       const kinematics::ArmKinematics& arm, Scalar dt_s, std::size_t m) noexcept {
    const Entry& last = run_[m + i];
    return i + motion::predict(last.move, last.speed, arm, dt_s, out + i, n - i);
  }

  std::array<Entry, Capacity + 1> run_{};  // run_[0]: the state a run started from
  std::size_t count_ = 0;
  const kinematics::ArmKinematics* arm_ = nullptr;
  Scalar dt_s_ = 0.0;
  std::size_t reused_ = 0, stepped_ = 0;
};

}  // namespace vigil::motion
