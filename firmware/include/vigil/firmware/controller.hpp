// The controller core: one deterministic 16 ms step, all memory allocated at construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "vigil/core/fixed_fifo.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/random.hpp"
#include "vigil/core/result.hpp"
#include "vigil/firmware/config.hpp"
#include "vigil/firmware/types.hpp"
#include "vigil/motion/move.hpp"

namespace vigil::firmware {

/// What is wrong with a ControllerConfig, by group of fields.
enum class ConfigError : std::uint8_t {
  Dof,
  CycleNs,
  TableQIndex,
  JointLimits,      ///< q_min/q_max, qd/qdd limits, initial_q_rad
  CartesianLimits,  ///< linear/angular speed and acceleration, IK step
  Jog,
  Stopping,  ///< estop deceleration, monitor speed slew, standstill threshold
  Heartbeat,
  Noise,
  NativeObstacles,
};
[[nodiscard]] const char* to_string(ConfigError e) noexcept;

/// Ok when cfg is usable, else the first bad field's group and a message naming the field.
/// Called at init only (the message is a std::string).
[[nodiscard]] Status<Error<ConfigError>> check_config(const ControllerConfig& cfg);

/// The motion limits the controller derives from its config (what the watchdog must use with
/// motion::plan; motion::step itself only needs the published MoveState and the arm).
[[nodiscard]] motion::MotionLimits motion_limits(const ControllerConfig& cfg) noexcept;

/// The motion::MoveRequest the controller plans for a move whose targets are resolved (as
/// published in RobotState::motion.spec: joint targets filled in for Cartesian targets).
[[nodiscard]] motion::MoveRequest move_request(const MoveSpec& resolved,
                                               const ControllerConfig& cfg) noexcept;

/// Rebuilds the executor state from the fields a state message carries (resolved spec,
/// q_start, path s / sd, the current command, whether a stop is in progress): plans the move
/// from q_start exactly as the controller did, then sets the progress. The result equals the
/// published CurrentMotion::state (up to the informational `cycles`). False if it cannot be
/// planned.
[[nodiscard]] bool rebuild_move_state(const ControllerConfig& cfg, const MoveSpec& resolved,
                                      const JointArray& q_start, Scalar path_s, Scalar path_sd,
                                      const JointArray& q_cmd, bool stopping,
                                      motion::MoveState& out) noexcept;

/// Adept-style controller core (docs/firmware.md). No heap, no exceptions, no syscalls, no
/// global state after construction; the same input sequence gives bit-identical outputs.
class Controller {
 public:
  /// Broken precondition (!check_config(cfg).ok()) aborts with a message.
  explicit Controller(const ControllerConfig& cfg) noexcept;

  /// Loads the AUTO program (copied). Call at init; false (and nothing loaded) when
  /// n > kMaxProgramLength or moves is null with n > 0.
  [[nodiscard]] bool load_program(const MoveSpec* moves, std::size_t n) noexcept;

  /// One cycle. Host messages in `in` are applied in the next cycle.
  void step(const StepInput& in, StepOutput& out) noexcept;

  [[nodiscard]] const ControllerConfig& config() const noexcept { return cfg_; }

 private:
  struct Jog {
    bool active = false;
    bool blocked = false;  ///< stopped at a limit / IK boundary: wait for key release
    JogMode mode = JogMode::None;
    std::uint8_t axis = 0;
    std::int8_t dir = 0;
    motion::PathState u{};       ///< distance along the jog direction (rad or m) and speed
    JointArray q0{};             ///< joints at jog start
    Vec3 p0 = Vec3::Zero();      ///< Cartesian jog: tool position at start
    Quat r0 = Quat::Identity();  ///< Cartesian jog: tool orientation at start
    Vec3 e = Vec3::UnitX();      ///< Cartesian jog: unit direction / rotation axis, world
    bool rotation = false;
  };

  void latch(StopReason r, std::uint16_t code) noexcept;
  void apply_host_messages(const StepInput& in, StepOutput& out) noexcept;
  [[nodiscard]] AckCode apply_request(const HostMessage& m) noexcept;
  void apply_decision(const HeartbeatDecision& d) noexcept;
  void note_echo(std::uint32_t state_seq) noexcept;
  void update_supervision(std::int64_t now_ns) noexcept;
  [[nodiscard]] bool standstill(const StepInput& in) const noexcept;
  void run_auto() noexcept;
  void start_next_move() noexcept;
  void abort_program() noexcept;
  void publish_next_motion(protocol::MotionState& m) const noexcept;
  void run_jog(const PendantInput& p) noexcept;
  void jog_cycle(const PendantInput& p, bool key_same, bool allow) noexcept;
  /// One jog cycle's profile bounds along the jog coordinate (rad or m): nominal speed, speed
  /// cap, acceleration, hard-stop deceleration, and where the jog must end.
  struct JogProfile {
    Scalar v_nom = 0.0, v_cap = motion::kNoEnd, accel = 0.0, stop_decel = 0.0;
    Scalar remaining = motion::kNoEnd;
  };
  [[nodiscard]] JogProfile joint_jog_profile(Scalar pend,
                                             const Eigen::Matrix<Scalar, 6, 6>& J) const noexcept;
  [[nodiscard]] JogProfile cartesian_jog_profile(
      Scalar pend, const Eigen::Matrix<Scalar, 6, 6>& J) const noexcept;
  /// The joints at jog coordinate u.s; false at the boundary of the reachable/limited space.
  [[nodiscard]] bool jog_joints(Scalar s, bool at_end, const ArmJoints& qa,
                                JointArray& q) const noexcept;
  void native_check() noexcept;
  void fill_output(const StepInput& in, StepOutput& out) noexcept;
  void fill_measured(const StepInput& in, StepOutput& out) noexcept;
  void fill_motion(protocol::MotionState& m, CurrentMotion& x) const noexcept;
  void fill_stop_and_program(StepOutput& out) noexcept;
  [[nodiscard]] std::uint64_t next_random() noexcept;

  ControllerConfig cfg_;
  motion::MotionLimits lim_{};
  Scalar dt_ = 0.016;

  std::array<MoveSpec, kMaxProgramLength> program_{};
  std::size_t program_len_ = 0;
  std::size_t pc_ = 0;
  ProgramState program_state_ = ProgramState::None;

  FixedFifo<MoveSpec, kMotionQueueCapacity> queue_{};  ///< motion instructions waiting

  bool move_active_ = false;
  MoveSpec move_spec_{};
  motion::MoveState move_{};

  motion::SpeedState speed_{};
  Scalar monitor_cmd_pct_ = 100.0;

  FixedVector<HostMessage, kMaxHostMessagesPerCycle> pending_{};
  std::int64_t pending_time_ns_ = 0;
  std::array<std::uint32_t, 5> last_seq_{};
  std::array<bool, 5> seen_seq_{};

  bool started_ = false;
  std::int64_t start_time_ns_ = 0;
  bool hb_seen_ = false;
  std::int64_t hb_arrival_ns_ = 0;
  std::int64_t hb_age_ns_ = 0;
  Supervision supervision_ = Supervision::Off;
  Supervision hb_supervision_ = Supervision::Off;
  Supervision echo_supervision_ = Supervision::Off;

  /// Published states: seq -> controller time of the cycle they came from (0 seq = empty).
  struct EchoEntry {
    std::uint32_t seq = 0;
    std::int64_t time_ns = 0;
  };
  std::array<EchoEntry, kEchoRingCapacity> echo_ring_{};
  std::int64_t prev_step_time_ns_ = 0;
  bool echo_seen_ = false;
  std::int64_t echo_state_time_ns_ = 0;
  std::int64_t echo_age_ns_ = 0;
  std::uint32_t echo_unknown_ = 0;
  std::uint32_t heartbeat_estops_ = 0;
  bool estop_from_heartbeat_ = false;
  /// Per kind: the request seq last applied from a heartbeat's decision and its outcome, so
  /// that the request itself, arriving later, is acknowledged with the same code.
  std::array<std::uint32_t, 5> hb_copy_seq_{};
  std::array<AckCode, 5> hb_copy_code_{};
  std::uint32_t degradations_ = 0;
  std::uint32_t ok_cycles_ = 0;
  bool hb_hold_ = false;

  StopReason latched_ = StopReason::None;
  std::uint16_t fault_code_ = 0;
  StopReason last_stop_ = StopReason::None;
  StopReason prev_reason_ = StopReason::None;
  std::uint32_t stops_ = 0;

  Mode mode_ = Mode::Auto;
  bool prev_reset_ = false;
  bool prev_start_ = false;

  Jog jog_{};
  JointArray q_cmd_{};
  JointArray q_cmd_prev_{};
  std::array<bool, kMaxNativeObstacles> inside_{};

  SplitMix64 rng_{0};
  JointArray noise_phase_{};

  std::uint8_t beep_level_ = 0;
  std::uint16_t message_code_ = 0;
  std::uint64_t cycle_ = 0;
  std::uint32_t instructions_done_ = 0;
};

}  // namespace vigil::firmware
