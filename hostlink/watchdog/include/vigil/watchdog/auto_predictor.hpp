// AUTO prediction: rebuild the controller's move executor from the published motion and step
// it forward with common/motion (the firmware's own code) over the horizon.
#pragma once

#include <array>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/kinematics/arm.hpp"
#include "vigil/motion/move.hpp"
#include "vigil/motion/prediction_memo.hpp"
#include "vigil/watchdog/decision.hpp"
#include "vigil/watchdog/swept_check.hpp"
#include "vigil/watchdog/watchdog_params.hpp"
#include "vigil/wire/messages.hpp"

namespace vigil::watchdog {

/// A predicted path with the stopping figures in its own path units.
///
/// AUTO paths may run across the end of the current move into the next one (the controller
/// publishes it): points of the next move have sigma = next_sigma0 + s of the next move, and
/// `next_ctx` holds that move's stopping figures in its own units, with sigma_origin =
/// next_sigma0. The decision takes the context of the move in which the first violation lies.
struct PredictedPath {
  FixedVector<PathPoint, kMaxPathPoints> points;
  MotionContext ctx;      ///< speed, decelerations, stop distance (mode/time filled by the caller)
  bool has_next = false;  ///< points beyond the current move belong to the next move
  Scalar next_sigma0 = 0.0;  ///< sigma at which the next move starts
  MotionContext next_ctx;    ///< the next move's figures (margin filled by the caller)
};

/// The next move as the controller will start it.
struct NextMove {
  motion::MoveState move{};  ///< planned from where the current move ends
  Scalar gap_s = 0.0;        ///< standstill before it starts (DELAYs, the rest of a current DELAY)
};

/// Appends `p` to the path, keeping at most kMaxPathPoints (later points replace the last).
void append_point(PredictedPath& path, const PathPoint& p) noexcept;

/// What one AUTO prediction starts from and how far it looks (AutoPredictor::predict).
struct PredictRequest {
  const motion::MoveState* move = nullptr;    ///< the current move (kind None: none runs)
  const motion::SpeedState* speed = nullptr;  ///< monitor speed and heartbeat scale now
  JointArray q_now{};                         ///< command joints now, rad
  Scalar reaction_s = 0.0;                    ///< until an e-stop sent now takes effect
  Scalar lookahead_s = 0.0;                   ///< warning look-ahead beyond the stop
  Scalar brake_factor = 1.0;                  ///< share of the nominal braking relied on
  Scalar slow_factor = 1.0;                   ///< share of the slow-down decel relied on
  Scalar step_s = 0.016;                      ///< time between path points
  const NextMove* next = nullptr;             ///< the published next move, if any
};

struct PredictCycles;  // auto_predictor.cpp

class AutoPredictor {
 public:
  AutoPredictor(const kinematics::ArmKinematics& arm, const ControllerLimits& limits) noexcept
      : arm_(arm), limits_(limits) {}

  /// Rebuilds the executor state of the current move (motion::plan from the published start,
  /// then the published s, ds/dt and command joints) and the speed state. False when no
  /// joint/linear move is in progress or the move cannot be re-planned.
  [[nodiscard]] bool reconstruct(const wire::RobotState& st, motion::MoveState& move,
                                 motion::SpeedState& speed) const noexcept;

  /// Speed state of the published sample (slewed monitor speed, heartbeat scale and target).
  [[nodiscard]] motion::SpeedState speed_state(const wire::RobotState& st) const noexcept;

  /// The published next move, resolved and planned as the firmware will when it starts it:
  /// from `q_from` (where the current move ends, or the command joints when none runs).
  /// False when there is none or the controller would refuse it (it stops there).
  [[nodiscard]] bool reconstruct_next(const wire::RobotState& st, const JointArray& q_from,
                                      NextMove& next) const noexcept;

  /// The motion request of a wire move started at q_from: Cartesian targets resolved to the
  /// joints nearest q_from (table from the move), as the firmware does. False: unreachable.
  [[nodiscard]] bool resolve(const wire::Move& m, const JointArray& q_from,
                             motion::MoveRequest& req) const noexcept;

  /// Steps the move forward until reaction_s + braking + lookahead_s (or the move's end) and
  /// fills `out` with poses every step_s; sigma = path parameter s (0..1 of this move).
  /// Stop distance: the path after reaction_s on the nominal profile, then the controller's
  /// controlled stop (motion::stopping), divided by brake_factor. With `next`, the prediction
  /// continues into the next move when the current one ends within the horizon (`move` may
  /// then be a finished/empty move: kind None means "standing, next move ahead").
  void predict(const PredictRequest& request, PredictedPath& out) noexcept;

  /// Whole path of a move from q_start (pre-motion check): poses at n+1 evenly spaced s.
  [[nodiscard]] motion::PlanStatus plan_path(const motion::MoveRequest& req,
                                             const JointArray& q_start, std::size_t n,
                                             PredictedPath& out,
                                             motion::MoveState* state_out = nullptr) const noexcept;

  [[nodiscard]] const ControllerLimits& limits() const noexcept { return limits_; }
  [[nodiscard]] Scalar dt() const noexcept { return static_cast<Scalar>(limits_.cycle_ns) * 1e-9; }

 private:
  const kinematics::ArmKinematics& arm_;
  ControllerLimits limits_;
  [[nodiscard]] motion::PlanStatus plan_current(const wire::RobotState& st,
                                                motion::MoveState& move) const noexcept;
  // The steps of predict(): the moves stepped into scratch_ (cycles in n, the speed state at
  // the next move's start in sp), the stopping figures of the current and the next move, the
  // path points.
  void step_moves(const PredictRequest& r, PredictCycles& n, motion::SpeedState& sp) noexcept;
  void current_context(const PredictRequest& r, const PredictCycles& n, Scalar bf,
                       MotionContext& c) const noexcept;
  void next_context(const PredictRequest& r, const PredictCycles& n, Scalar bf,
                    const motion::SpeedState& sp, PredictedPath& out) const noexcept;
  void subsample(const PredictRequest& r, const PredictCycles& n,
                 PredictedPath& out) const noexcept;
  std::array<motion::PredictedSample, kMaxPredictCycles> scratch_{};
  // The last prediction of the current and of the next move: the next sample (two cycles
  // later) starts from a state they passed through, so only the new cycles are stepped.
  motion::PredictionMemo<kMaxPredictCycles> current_memo_, next_memo_;
  // motion::plan is a pure function of the move, its start and the (fixed) arm and limits:
  // successive samples of one move replan the same inputs, so the last plan is kept. The key
  // is compared bytewise (equal bytes, equal inputs; a mismatch only replans).
  struct PlanKey {
    wire::Move spec{};
    JointArray q_a{}, q_b{};
  };
  mutable PlanKey current_key_{}, next_key_{};
  mutable motion::MoveState current_plan_{}, next_plan_{};
  mutable bool current_valid_ = false, next_valid_ = false;
  mutable motion::PlanStatus current_status_ = motion::PlanStatus::Ok,
                             next_status_ = motion::PlanStatus::Ok;
  mutable bool next_resolved_ = false;
};

}  // namespace vigil::watchdog
