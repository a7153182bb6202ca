// All fixed capacities of Vigil in one place (iceoryx habit: limits live together).
#pragma once

#include <cstddef>
#include <cstdint>

namespace vigil {

/// A file-size limit and its name, for messages ("above kMaxParamsFileBytes = 1048576 bytes").
struct ByteLimit {
  std::size_t bytes;
  const char* name;
};

/// Joints of the whole cell mechanism (6 arm joints + rotary table + spare).
inline constexpr std::size_t kMaxJoints = 8;
/// Joints of the arm itself (Viper s650 class).
inline constexpr std::size_t kArmJoints = 6;
/// Links of a cell's kinematic tree (URDF links, fixed bodies included): room for four arms
/// beside the reference cell's fixtures (docs/limits.md, "Capacities").
inline constexpr std::size_t kMaxLinks = 64;
/// Collision bodies of a scene (one convex shape each; a link may own several): a cell of
/// about 400 bodies (docs/geometry.md, "Scale"), with room to spare.
inline constexpr std::size_t kMaxBodies = 512;
/// Collision pairs that a scene tests: one arm among about 400 bodies is about 4700 pairs.
/// Every per-pair array of the watchdog's swept check is this long (docs/limits.md).
inline constexpr std::size_t kMaxPairs = 8192;
/// Vertices of the expanding polytope of one penetration-depth query (EPA): the GJK
/// tetrahedron plus one per iteration (DistanceRequest::max_penetration_iterations is capped).
inline constexpr std::size_t kMaxEpaVertices = 260;
/// Inverse-kinematics solutions of a 6R spherical-wrist arm.
inline constexpr std::size_t kMaxIkSolutions = 8;
/// Motion instructions queued in the controller (AUTO mode).
inline constexpr std::size_t kMotionQueueCapacity = 64;
/// Instructions of the program loaded into the controller at init (AUTO mode).
inline constexpr std::size_t kMaxProgramLength = 1024;
/// Instructions the controller looks ahead (queue, then program) for the next motion it
/// publishes (DELAYs in between are summed; firmware::CurrentMotion::next).
inline constexpr std::size_t kNextMotionLookahead = 8;
/// Watchdog link-health estimator: 1 s buckets of loss bursts kept (window + decay,
/// docs/watchdog.md).
inline constexpr std::size_t kLinkHealthBuckets = 64;
/// Watchdog link-health estimator: newest round trips the windowed RTT tail (p99) is taken over.
inline constexpr std::size_t kRttTailSamples = 256;
/// Watchdog horizon: most extra state periods for lost packets (horizon.max_retry_periods <=
/// this).
inline constexpr int kMaxRetryPeriods = 16;
/// Requests the PC side keeps awaiting their acknowledgement (older ones count as missed).
inline constexpr std::size_t kMaxPendingRequests = 32;
/// Cycles one watchdog prediction may step (horizon / cycle), before subsampling to
/// kMaxPathPoints.
inline constexpr std::size_t kMaxPredictCycles = 512;
/// Stops and slow-downs the watchdog keeps for its report (later ones are counted, not kept).
inline constexpr std::size_t kMaxKeptEvents = 512;
/// Most busy processes a scenario or --load may ask for.
inline constexpr int kMaxLoadProcesses = 16;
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
static_assert(kHostBudgetHeartbeat + kHostBudgetMonitorSpeed + kHostBudgetEStop +
                  kHostBudgetFeedback + kHostBudgetMotion <=
              kMaxHostMessagesPerCycle);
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
/// Published states the controller remembers (seq -> its controller time) for the echo age:
/// 64 states at the 32 ms state period = 2 s, beyond every echo threshold (docs/firmware.md).
inline constexpr std::size_t kEchoRingCapacity = 64;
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
/// Predicted tool points a watchdog trace row keeps (the path decimated evenly, first and last
/// kept) for vigil-view --replay: 12 bytes each, reserved with the rows.
inline constexpr std::size_t kWatchdogTracePathPoints = 32;
/// Bisection depth of the watchdog's swept check between two predicted poses.
inline constexpr std::size_t kMaxSweepDepth = 8;
/// Packets a link-impairment delay queue can hold per direction.
inline constexpr std::size_t kLinkQueueCapacity = 1024;

/// Link impairment: outage windows per direction and timeline entries one plan can hold.
inline constexpr std::size_t kMaxLinkOutages = 16;
inline constexpr std::size_t kMaxLinkTimelineEntries = 64;
/// Cell fingerprint on the wire: SHA-256 (docs/cell.md, "Cell fingerprint").
inline constexpr std::size_t kCellFingerprintBytes = 32;
/// Cell label on the wire (the controller's cell folder, tail kept), NUL included.
inline constexpr std::size_t kCellLabelChars = 64;
/// Watchdog diagnostics on the wire: a pair's name, NUL included.
inline constexpr std::size_t kDiagPairChars = 96;

/// vigil-view (docs/tools/vigil-view.md): WebSocket clients at once, HTTP request header
/// bytes, WebSocket control message bytes, messages queued per client before it is dropped.
inline constexpr std::size_t kViewerMaxClients = 32;
inline constexpr std::size_t kViewerMaxHeaderBytes = 8192;
inline constexpr std::size_t kViewerMaxWsMessageBytes = 1024;
inline constexpr std::size_t kViewerMaxQueuedMessages = 64;
/// vigil-view --replay: rows of one trace (a 10 min run at 16 ms is 37500 rows).
inline constexpr std::size_t kViewerMaxReplayRows = 200000;
/// vigil-view --replay-root: run folders listed, and runs loaded at once (each holds its traces
/// and its cell's Scene; one without a watching page is unloaded for a new one).
inline constexpr std::size_t kViewerMaxReplayRuns = 4096;
inline constexpr std::size_t kViewerMaxOpenRuns = 8;

// ---- Input limits (docs/limits.md): checked before the work they bound ---------------
// File sizes: every reader goes through read_text_file (vigil/core/text_file.hpp), which
// refuses non-regular files and anything above its limit before reading it.

/// params.yaml (every section): the reference file is 8 KB.
inline constexpr ByteLimit kMaxParamsFileBytes{1u << 20, "kMaxParamsFileBytes"};
/// Programs (.prg), also as scenario templates before rendering.
inline constexpr ByteLimit kMaxProgramFileBytes{1u << 20, "kMaxProgramFileBytes"};
/// Pendant (.pnd/.pendant) and heartbeat (.hb) scripts, also as templates.
inline constexpr ByteLimit kMaxScriptFileBytes{1u << 20, "kMaxScriptFileBytes"};
/// Scenario files (.yaml) and link-impairment timelines.
inline constexpr ByteLimit kMaxScenarioFileBytes{1u << 20, "kMaxScenarioFileBytes"};
/// URDF and SRDF files.
inline constexpr ByteLimit kMaxCellFileBytes{4u << 20, "kMaxCellFileBytes"};
/// --dds-config XML (Cyclone DDS configuration).
inline constexpr ByteLimit kMaxDdsConfigFileBytes{256u << 10, "kMaxDdsConfigFileBytes"};
/// Mesh files (STL/OBJ): a binary STL of kMaxMeshTriangles is 10 MB.
inline constexpr ByteLimit kMaxMeshFileBytes{32u << 20, "kMaxMeshFileBytes"};
/// CSV files read back by the scenario tools (traces, ground truth).
inline constexpr ByteLimit kMaxCsvFileBytes{256u << 20, "kMaxCsvFileBytes"};

/// YAML documents: nodes (scalars, lists, mappings) and nesting, counted by an event pass
/// before any node tree is built (a 1 MB file of "[0,0,0,..." would otherwise take 100+ MB).
inline constexpr std::size_t kMaxYamlNodes = 20000;
inline constexpr std::size_t kMaxYamlDepth = 32;

/// Template expressions ({{ ... }}, FOR bounds): characters and nesting of (), unary signs
/// and calls; the parser recurses once per level.
inline constexpr std::size_t kMaxExpressionChars = 4096;
inline constexpr std::size_t kMaxExpressionDepth = 64;
/// Nested {{#for}} blocks of one template.
inline constexpr std::size_t kMaxTemplateLoopDepth = 8;
/// Loop bodies one template renders in all (every {{#for}}, nested ones counted per pass).
inline constexpr std::size_t kMaxTemplateRepetitions = 10000;
/// Largest magnitude of a {{#for}} bound, refused before it is rounded to an integer.
inline constexpr double kMaxTemplateLoopBound = 1e9;
/// Text a template renders to: a program or pendant script, bounded like the file it stands for.
inline constexpr ByteLimit kMaxTemplateRenderedBytes{kMaxProgramFileBytes.bytes,
                                                     "kMaxTemplateRenderedBytes"};
/// Template lines processed in all, loops re-processing theirs (the work of one rendering):
/// a worst case, 16 MiB of 4000-character expressions, fails in under a second.
inline constexpr ByteLimit kMaxTemplateWorkBytes{16u << 20, "kMaxTemplateWorkBytes"};

/// Meshes, checked before qhull runs: triangles of an STL, vertices of a mesh (before the
/// hull; qhull's time and memory grow with them), and the largest coordinate after scaling.
inline constexpr std::size_t kMaxMeshTriangles = 200000;
inline constexpr std::size_t kMaxMeshVertices = 100000;
/// Largest coordinate of any mesh vertex, pose or shape, metres: a cell is a few metres;
/// 1e37 m would turn every clearance into rounding noise.
inline constexpr double kMaxCoordinateM = 100.0;
/// Largest magnitude of an angle given where no joint limit bounds it (pose roll/pitch/yaw on
/// a command line, a continuous or unlimited joint in --joints), degrees: two turns.
inline constexpr double kMaxAngleDeg = 720.0;

}  // namespace vigil
