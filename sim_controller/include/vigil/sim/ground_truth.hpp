// Ground truth of the emulator: the robot's true clearance every cycle, outside the firmware.
//
// The firmware never sees this: it is the emulator's own measurement of what really happened
// (the plant's true joints against the cell's full geometry, with the same geometry engine as
// the watchdog), so that a scenario can prove "no contact" or show one.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/histogram.hpp"
#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"

namespace vigil::geometry {
class Scene;
struct ClearanceRequest;
struct ClearanceResult;
}  // namespace vigil::geometry

namespace vigil::sim {

struct GroundTruthOptions {
  /// Bounded-time query: pairs whose bounding volumes are farther apart than this (m) are
  /// not computed exactly. A cycle whose pairs are all that far reports a proven lower
  /// bound (> exact_within_m) instead of the exact clearance; contacts are never missed.
  Scalar exact_within_m = 0.25;
};

/// The clearance of one cycle.
struct GroundTruthSample {
  Scalar clearance_m =
      std::numeric_limits<Scalar>::infinity();  ///< signed; a lower bound if !exact
  bool exact = false;
  bool contact = false;  ///< some pair below zero clearance, or a failed query (fail safe)
  int pair = -1;         ///< closest pair (Scene pair index), -1 if none
};

enum class GroundTruthError : std::uint8_t { Scene };
const char* to_string(GroundTruthError e) noexcept;

class GroundTruth {
 public:
  /// Builds the scene of all the cell's collision pairs (heap: at init only).
  static Result<std::unique_ptr<GroundTruth>, Error<GroundTruthError>> create(
      const cell::CellModel& cell, const GroundTruthOptions& options = {});
  ~GroundTruth();
  GroundTruth(const GroundTruth&) = delete;
  GroundTruth& operator=(const GroundTruth&) = delete;

  /// At init: one query at q that is not counted (touches the scene's memory, warms the caches).
  /// Returns that pose's clearance: the controller refuses a start pose in contact.
  GroundTruthSample prime(const JointArray& q_rad) noexcept;

  /// One cycle: clearance at the plant's true joints (rad). noexcept, no heap, bounded.
  const GroundTruthSample& update(const JointArray& q_true_rad) noexcept;

  [[nodiscard]] const GroundTruthSample& last() const noexcept { return last_; }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycles_; }
  /// Cycles in which any pair was below zero clearance (or failed).
  [[nodiscard]] std::uint64_t contacts() const noexcept { return contacts_; }
  /// Cycles whose query failed (counted in contacts too).
  [[nodiscard]] std::uint64_t failed_queries() const noexcept { return failed_; }
  /// Minimum true clearance over the run (m), +inf before the first cycle.
  [[nodiscard]] Scalar min_clearance_m() const noexcept { return min_clearance_m_; }
  [[nodiscard]] int min_pair() const noexcept { return min_pair_; }
  /// Time of the first contact cycle (s from the first update), -1 if none.
  [[nodiscard]] double first_contact_s() const noexcept { return first_contact_s_; }
  /// Query cost per cycle (wall clock).
  [[nodiscard]] const LatencyHistogram& query_cost() const noexcept { return cost_; }
  [[nodiscard]] std::size_t pair_count() const noexcept;
  /// "<link>/<element> <-> <link>/<element>" (not real-time: allocates).
  [[nodiscard]] std::string pair_name(int pair) const;
  /// Report time: name of the run's closest pair ("" if none).
  [[nodiscard]] std::string min_pair_name() const {
    return min_pair_ >= 0 ? pair_name(min_pair_) : std::string();
  }
  /// The clearance of the last cycle in mm (NaN before the first one), for the trace.
  [[nodiscard]] double last_clearance_mm() const noexcept;

  void set_cycle_s(double cycle_s) noexcept { cycle_s_ = cycle_s; }

 private:
  GroundTruth() = default;
  std::unique_ptr<geometry::Scene> scene_;
  std::unique_ptr<geometry::ClearanceRequest> request_;
  std::unique_ptr<geometry::ClearanceResult> result_;
  GroundTruthSample last_{};
  std::uint64_t cycles_ = 0, contacts_ = 0, failed_ = 0;
  Scalar min_clearance_m_ = std::numeric_limits<Scalar>::infinity();
  int min_pair_ = -1;
  double first_contact_s_ = -1.0;
  double cycle_s_ = 0.016;
  LatencyHistogram cost_;
};

}  // namespace vigil::sim
