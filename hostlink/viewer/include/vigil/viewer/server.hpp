// vigil-view's HTTP + WebSocket server (Boost.Beast, one I/O thread): the page and its files,
// /api/state, /api/cell, /api/status, and /ws pushing every sample the feed produces.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/viewer/feed.hpp"

namespace vigil::viewer {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8031;                ///< 0: any free port (printed at start)
  std::filesystem::path web_dir;            ///< index.html, app.js (the bundled page)
  double duration_s = 0.0;                  ///< 0: until SIGINT/SIGTERM
  std::int64_t poll_period_ns = 4'000'000;  ///< how often the feed is polled
};

/// Files the server may send, by URL path: the page's folder and the cell's meshes. Nothing
/// else on disk is reachable, whatever the request's path says.
struct ServedFiles {
  std::map<std::string, std::filesystem::path> files;
  std::string cell_json;
};

/// What requests are served from: one feed with its files (live, --replay), or a folder of runs
/// (--replay-root) whose feeds are loaded when a page first names them (`?run=NAME`). Used on
/// the server's one thread only.
class Catalog {
 public:
  virtual ~Catalog() = default;
  /// The feed of `run` ("": the default one), never nullptr; the error says why there is none.
  [[nodiscard]] virtual Result<Feed*, Error<ViewerError>> feed(const std::string& run) = 0;
  /// The cell JSON (/api/cell) of a feed this catalog returned.
  [[nodiscard]] virtual const std::string& cell_json(const Feed& feed) const = 0;
  /// The file a URL path names (the page's files, the cells' meshes), nullptr when none.
  [[nodiscard]] virtual const std::filesystem::path* file(const std::string& url) const = 0;
  /// The feeds to poll now (appended to `out`).
  virtual void feeds(std::vector<Feed*>& out) = 0;
  /// A WebSocket client watches `feed` (attach) or has gone (detach): a feed with clients is
  /// never unloaded.
  virtual void attach(Feed& /*feed*/) {}
  virtual void detach(Feed& /*feed*/) {}
  /// GET / without ?run=: a page of its own (the list of runs); "": the viewer's index.html.
  [[nodiscard]] virtual std::string index_page() const { return ""; }
};

/// One feed and its files.
class SingleCatalog final : public Catalog {
 public:
  SingleCatalog(Feed& feed, const ServedFiles& files) : feed_(feed), files_(files) {}
  [[nodiscard]] Result<Feed*, Error<ViewerError>> feed(const std::string& run) override;
  [[nodiscard]] const std::string& cell_json(const Feed&) const override {
    return files_.cell_json;
  }
  [[nodiscard]] const std::filesystem::path* file(const std::string& url) const override;
  void feeds(std::vector<Feed*>& out) override { out.push_back(&feed_); }

 private:
  Feed& feed_;
  const ServedFiles& files_;
};

/// Runs until `stop` is set or the duration has passed. Prints "vigil-view: serving
/// http://ADDR:PORT/" on stdout once listening. Returns the exit code (0 ok, 1 run-time error).
int serve(const ServerOptions& options, Catalog& catalog, const std::atomic<bool>& stop);
inline int serve(const ServerOptions& options, Feed& feed, const ServedFiles& files,
                 const std::atomic<bool>& stop) {
  SingleCatalog catalog(feed, files);
  return serve(options, catalog, stop);
}

/// --replay-root DIR: every run folder below DIR (a folder with trace.csv, at most three levels
/// down, named by its path relative to DIR), each played by its own replay feed with the run's
/// own cell (or `cell_dir` when given), loaded on first use; at most kViewerMaxOpenRuns at once.
/// `page_files` are the page's files (index.html, app.js). Errors name the folder.
[[nodiscard]] Result<std::unique_ptr<Catalog>, Error<ViewerError>> make_replay_root(
    const std::filesystem::path& root, const std::filesystem::path& cell_dir,
    const std::map<std::string, std::filesystem::path>& page_files);

}  // namespace vigil::viewer
