// --replay-root: a folder of scenario runs (a battery's output), each run played on its own
// replay feed when a page names it (/?run=NAME), with the run's own cell.
#include <algorithm>
#include <cstdio>
#include <list>

#include "vigil/text/html.hpp"
#include "vigil/viewer/feed.hpp"
#include "vigil/viewer/server.hpp"

namespace vigil::viewer {
namespace {

namespace fs = std::filesystem;

using text::html_escape;

/// A cell loaded for drawing, shared by the runs that use it.
struct LoadedCell {
  fs::path dir;
  cell::CellModel model;
  std::string json;
  std::string url_prefix;  ///< its meshes' URLs
};

struct LoadedRun {
  std::string name;
  LoadedCell* cell = nullptr;
  std::unique_ptr<Feed> feed;
  int clients = 0;
};

class ReplayRoot final : public Catalog {
 public:
  ReplayRoot(fs::path root, fs::path cell_dir, const std::map<std::string, fs::path>& page_files)
      : root_(std::move(root)), cell_dir_(std::move(cell_dir)), files_(page_files) {}

  Status<Error<ViewerError>> scan() {
    std::error_code ec;
    if (!fs::is_directory(root_, ec))
      return Error<ViewerError>{ViewerError::BadInput, root_.string() + ": not a folder"};
    // Run folders: those with a trace.csv, at most three levels down (OUT/<scenario>/with).
    for (auto it = fs::recursive_directory_iterator(
             root_, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it.depth() >= 3) it.disable_recursion_pending();
      std::error_code fec;
      if (!it->is_directory(fec) || !fs::is_regular_file(it->path() / "trace.csv", fec)) continue;
      if (runs_.size() >= kViewerMaxReplayRuns) {
        return Error<ViewerError>{ViewerError::BadInput,
                                  root_.string() + ": more than kViewerMaxReplayRuns = " +
                                      std::to_string(kViewerMaxReplayRuns) + " run folders"};
      }
      runs_.push_back(fs::relative(it->path(), root_, fec).generic_string());
    }
    if (ec) return Error<ViewerError>{ViewerError::BadInput, root_.string() + ": " + ec.message()};
    if (runs_.empty()) {
      return Error<ViewerError>{
          ViewerError::BadInput,
          root_.string() + ": no run folder (a folder with trace.csv) in it or three levels below"};
    }
    std::sort(runs_.begin(), runs_.end());
    return {};
  }

  Result<Feed*, Error<ViewerError>> feed(const std::string& run) override {
    if (run.empty()) {
      return Error<ViewerError>{ViewerError::BadInput, "name a run: /?run=NAME (GET / lists them)"};
    }
    for (LoadedRun& r : loaded_) {
      if (r.name == run) return r.feed.get();
    }
    if (!std::binary_search(runs_.begin(), runs_.end(), run)) {
      return Error<ViewerError>{ViewerError::NotFound, "no run '" + run.substr(0, 200) + "' in " +
                                                           root_.string() + " (GET / lists them)"};
    }
    if (loaded_.size() >= kViewerMaxOpenRuns) {
      // Unload the oldest run nobody watches.
      const auto idle = std::find_if(loaded_.begin(), loaded_.end(),
                                     [](const LoadedRun& r) { return r.clients == 0; });
      if (idle == loaded_.end()) {
        return Error<ViewerError>{ViewerError::Busy,
                                  "already " + std::to_string(kViewerMaxOpenRuns) +
                                      " runs watched at once (kViewerMaxOpenRuns)"};
      }
      loaded_.erase(idle);
    }
    const fs::path dir = root_ / run;
    auto found = cell_for(dir);
    if (!found) return found.error();
    LoadedCell* cell = *found;
    auto f = make_replay_feed(dir, cell->model);
    if (!f) return Error<ViewerError>{f.error().code, run + ": " + f.error().message};
    std::fprintf(stderr, "[vigil-view] replay of %s, cell %s\n", dir.string().c_str(),
                 cell->dir.string().c_str());
    loaded_.push_back(LoadedRun{run, cell, std::move(*f), 0});
    return loaded_.back().feed.get();
  }

  const std::string& cell_json(const Feed& feed) const override {
    for (const LoadedRun& r : loaded_)
      if (r.feed.get() == &feed) return r.cell->json;
    static const std::string kNone = "{}";
    return kNone;
  }

  const fs::path* file(const std::string& url) const override {
    const auto it = files_.find(url);
    return it == files_.end() ? nullptr : &it->second;
  }

  void feeds(std::vector<Feed*>& out) override {
    for (LoadedRun& r : loaded_) out.push_back(r.feed.get());
  }
  void attach(Feed& feed) override { count(feed, +1); }
  void detach(Feed& feed) override { count(feed, -1); }

  std::string index_page() const override {
    std::string o =
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Vigil - "
        "runs</title>\n"
        "<style>body{margin:1.5em;background:#15181d;color:#e6e6e6;font:14px/1.5 "
        "system-ui,sans-serif}"
        "a{color:#78dce8}li{margin:2px 0}</style>\n</head>\n<body>\n<h1>Vigil replay: " +
        html_escape(root_.string()) + "</h1>\n<p>" + std::to_string(runs_.size()) +
        " runs; each opens in the viewer.</p>\n<ul id=\"runs\">\n";
    for (const std::string& r : runs_) {
      o += "<li><a href=\"/?run=" + html_escape(text::url_path_escape(r)) + "\">" + html_escape(r) +
           "</a></li>\n";
    }
    return o + "</ul>\n</body>\n</html>\n";
  }

 private:
  void count(Feed& feed, int d) {
    for (LoadedRun& r : loaded_)
      if (r.feed.get() == &feed) r.clients += d;
  }

  /// The run's cell (--cell, else controller.json's cell_dir, else the reference cell), loaded
  /// once.
  Result<LoadedCell*, Error<ViewerError>> cell_for(const fs::path& run_dir) {
    fs::path dir = cell_dir_;
    std::error_code ec;
    if (dir.empty()) {
      const fs::path run_cell = run_cell_dir(run_dir);
      dir = !run_cell.empty() && fs::is_directory(run_cell, ec) ? run_cell
                                                                : cell::reference_cell_dir();
    }
    const fs::path key = fs::weakly_canonical(dir, ec);
    for (auto& c : cells_)
      if (c.dir == key) return &c;
    if (cells_.size() >= kViewerMaxOpenRuns) {
      // Forget the cells no loaded run draws (and their mesh URLs).
      for (auto it = cells_.begin(); it != cells_.end();) {
        const bool used = std::any_of(loaded_.begin(), loaded_.end(),
                                      [&](const LoadedRun& r) { return r.cell == &*it; });
        if (used) {
          ++it;
          continue;
        }
        for (auto f = files_.begin(); f != files_.end();)
          f = f->first.rfind(it->url_prefix, 0) == 0 ? files_.erase(f) : std::next(f);
        it = cells_.erase(it);
      }
    }
    auto model = cell::load_cell(key);
    if (!model) {
      return Error<ViewerError>{ViewerError::BadInput,
                                "cell " + key.string() + ": " + model.error().message};
    }
    cells_.push_back(LoadedCell{key, std::move(*model), "",
                                "/cell/" + std::to_string(cells_made_++) + "/mesh/"});
    LoadedCell& c = cells_.back();
    std::map<std::string, fs::path> meshes;
    c.json = viewer::cell_json(c.model, meshes, c.url_prefix).dump();
    files_.insert(meshes.begin(), meshes.end());
    return &c;
  }

  fs::path root_, cell_dir_;
  std::map<std::string, fs::path> files_;
  std::vector<std::string> runs_;
  std::list<LoadedCell> cells_;  ///< stable addresses: runs point at them
  std::list<LoadedRun> loaded_;  ///< oldest first
  std::size_t cells_made_ = 0;
};

}  // namespace

Result<std::unique_ptr<Catalog>, Error<ViewerError>> make_replay_root(
    const fs::path& root, const fs::path& cell_dir,
    const std::map<std::string, fs::path>& page_files) {
  auto c = std::make_unique<ReplayRoot>(root, cell_dir, page_files);
  if (auto st = c->scan(); !st) return st.error();
  return std::unique_ptr<Catalog>(std::move(c));
}

}  // namespace vigil::viewer
