// Where vigil-view's samples come from: the DDS domain (live) or a scenario run folder (replay).
// A feed runs on the server's one I/O thread: poll() is called every few milliseconds.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/result.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/viewer/json.hpp"

namespace vigil::viewer {

/// NotFound: a run the catalog does not hold; Busy: every open run is watched.
enum class ViewerError : std::uint8_t {
  BadInput = 0,
  Dds = 1,
  Security = 2,
  Io = 3,
  NotFound = 4,
  Busy = 5
};
const char* to_string(ViewerError e) noexcept;

class Feed {
 public:
  virtual ~Feed() = default;
  /// New messages for the WebSocket clients (JSON text), oldest first. now_ns: CLOCK_MONOTONIC.
  virtual void poll(std::int64_t now_ns, std::vector<std::string>& out) = 0;
  /// The latest sample as /api/state returns it (`{"have_state": false}` before the first).
  [[nodiscard]] virtual std::string latest() const = 0;
  /// A control message from a page; the BadInput error says why not (sent back to the page).
  virtual Status<Error<ViewerError>> command(const nlohmann::json& cmd, std::int64_t now_ns) = 0;
  /// A WebSocket client has connected (replay: the first one starts the clock).
  virtual void on_client() {}
  /// /api/status: source, counters, replay position.
  [[nodiscard]] virtual nlohmann::json status() const = 0;
};

/// The live feed: a DDS participant with the viewer identity reading vigil_state and
/// vigil_diagnostics. It never creates a writer.
[[nodiscard]] Result<std::unique_ptr<Feed>, Error<ViewerError>> make_live_feed(
    const wire::LinkOptions& link, const cell::CellModel& cell, std::string& banner);

/// The replay feed over RUN_DIR/trace.csv (required) and RUN_DIR/watchdog-trace.csv (optional).
/// Errors name the file, line and column.
[[nodiscard]] Result<std::unique_ptr<Feed>, Error<ViewerError>> make_replay_feed(
    const std::filesystem::path& run_dir, const cell::CellModel& cell);

/// The cell folder a run used (RUN_DIR/controller.json "cell_dir"), empty when not known.
[[nodiscard]] std::filesystem::path run_cell_dir(const std::filesystem::path& run_dir);

}  // namespace vigil::viewer
