// All fixed capacities of Vigil in one place (iceoryx habit: limits live together).
#pragma once

#include <cstddef>
#include <cstdint>

namespace vigil {

/// Joints of the whole cell mechanism (6 arm joints + rotary table + spare).
inline constexpr std::size_t kMaxJoints = 8;
/// Joints of the arm itself (Viper s650 class).
inline constexpr std::size_t kArmJoints = 6;
/// Links of a cell's kinematic tree (URDF links, fixed bodies included).
inline constexpr std::size_t kMaxLinks = 32;
/// Collision bodies of a scene (one convex shape each; a link may own several).
inline constexpr std::size_t kMaxBodies = 64;
/// Collision pairs that a scene tests.
inline constexpr std::size_t kMaxPairs = 512;
/// Inverse-kinematics solutions of a 6R spherical-wrist arm.
inline constexpr std::size_t kMaxIkSolutions = 8;
/// Motion instructions queued in the controller (AUTO mode).
inline constexpr std::size_t kMotionQueueCapacity = 64;
/// Instructions of the program loaded into the controller at init (AUTO mode).
inline constexpr std::size_t kMaxProgramLength = 1024;
/// Instructions the controller looks ahead (queue, then program) for the next motion it
/// publishes (DELAYs in between are summed; firmware::CurrentMotion::next).
inline constexpr std::size_t kNextMotionLookahead = 8;
/// Messages from the PC that one controller cycle accepts; the rest wait.
inline constexpr std::size_t kMaxHostMessagesPerCycle = 16;
/// Per-cycle budget per PC message kind, in firmware::HostMessageKind order (heartbeat,
/// monitor speed, e-stop, pendant feedback, motion). E-stops are handed over first, then the
/// newest heartbeat, then the rest; a flood of one kind cannot use another kind's share.
inline constexpr std::size_t kHostBudgetHeartbeat = 1;
inline constexpr std::size_t kHostBudgetMonitorSpeed = 2;
inline constexpr std::size_t kHostBudgetEStop = 4;
inline constexpr std::size_t kHostBudgetFeedback = 2;
inline constexpr std::size_t kHostBudgetMotion = 7;
static_assert(kHostBudgetHeartbeat + kHostBudgetMonitorSpeed + kHostBudgetEStop + kHostBudgetFeedback +
                  kHostBudgetMotion <= kMaxHostMessagesPerCycle);
/// Controller listener ring per PC message kind (samples that arrived, not yet polled).
inline constexpr std::size_t kHostRxRingCapacity = 128;
/// Controller: samples per kind waiting for their per-cycle budget after the rx link; a
/// flood beyond this is dropped and counted per kind.
inline constexpr std::size_t kHostStagingCapacity = 128;
/// Foreign (unbound) participants either endpoint remembers as intruders.
inline constexpr std::size_t kMaxIntruders = 16;
/// A sequence step larger than this from the same writer is implausible: rejected.
inline constexpr std::uint32_t kMaxSequenceStep = 1024;
/// Watchdog: RobotState samples of the bound controller held between two loop passes.
inline constexpr std::size_t kStateRxRingCapacity = 64;
/// Acknowledgements the controller emits in one cycle.
inline constexpr std::size_t kMaxAcksPerCycle = 16;
/// The controller's own obstacles (tool point check), as on the real controller.
inline constexpr std::size_t kMaxNativeObstacles = 4;
/// Vertices of one convex hull after reduction.
inline constexpr std::size_t kMaxHullVertices = 4096;
/// Samples the jog-motion identifier keeps.
inline constexpr std::size_t kMaxFitWindow = 64;
/// Predicted poses along the watchdog's horizon (one path, before swept refinement).
inline constexpr std::size_t kMaxPathPoints = 64;
/// Geometry queries the pre-motion check of one move may spend (not per state sample).
inline constexpr std::size_t kPremotionSweepQueries = 4096;
/// Rows the watchdog's --trace keeps (one per state sample: over 8 min at 32 ms).
inline constexpr std::size_t kMaxWatchdogTraceRows = 16384;
/// Bisection depth of the watchdog's swept check between two predicted poses.
inline constexpr std::size_t kMaxSweepDepth = 8;
/// Packets a link-impairment delay queue can hold per direction.
inline constexpr std::size_t kLinkQueueCapacity = 1024;

/// Link impairment: outage windows per direction and timeline entries one plan can hold.
inline constexpr std::size_t kMaxLinkOutages = 16;
inline constexpr std::size_t kMaxLinkTimelineEntries = 64;

}  // namespace vigil
