// vigil-view's HTTP + WebSocket server (Boost.Beast, one I/O thread): the page and its files,
// /api/state, /api/cell, /api/status, and /ws pushing every sample the feed produces.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "vigil/core/result.hpp"
#include "vigil/viewer/feed.hpp"

namespace vigil::viewer {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8031;                     ///< 0: any free port (printed at start)
  std::filesystem::path web_dir;                 ///< index.html, app.js (the bundled page)
  double duration_s = 0.0;                       ///< 0: until SIGINT/SIGTERM
  std::int64_t poll_period_ns = 4'000'000;       ///< how often the feed is polled
};

/// Files the server may send, by URL path: the page's folder and the cell's meshes. Nothing
/// else on disk is reachable, whatever the request's path says.
struct ServedFiles {
  std::map<std::string, std::filesystem::path> files;
  std::string cell_json;
};

/// Runs until `stop` is set or the duration has passed. Prints "vigil-view: serving
/// http://ADDR:PORT/" on stdout once listening. Returns the exit code (0 ok, 1 run-time error).
int serve(const ServerOptions& options, Feed& feed, const ServedFiles& files, const std::atomic<bool>& stop);

}  // namespace vigil::viewer
