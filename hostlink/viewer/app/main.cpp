// vigil-view: the cell live in a browser, or a scenario run replayed (docs/tools/vigil-view.md).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/viewer/feed.hpp"
#include "vigil/viewer/server.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

void usage() {
  std::printf(
      "usage: vigil-view [OPTIONS]            the live cell: state and watchdog diagnostics over "
      "DDS\n"
      "       vigil-view --replay RUN_DIR [OPTIONS]   a scenario run folder, with play/pause/seek\n"
      "       vigil-view --replay-root DIR [OPTIONS]  every run folder below DIR (a battery's "
      "output):\n"
      "                             / lists them, /?run=NAME plays one\n"
      "  --port P                   HTTP port, 0..65535 (default 8031; 0: any free port)\n"
      "  --bind ADDR                address to listen on (default 127.0.0.1: this machine only)\n"
      "  --cell DIR                 cell folder to draw (default: the run's cell in replay, else "
      "the\n"
      "                             reference cell)\n"
      "  --web DIR                  the page's folder (default: <executable>/../share/vigil/web)\n"
      "  --replay RUN_DIR           play RUN_DIR/trace.csv and RUN_DIR/watchdog-trace.csv (no "
      "DDS)\n"
      "  --replay-root DIR          serve every run folder below DIR, each with its own cell (no "
      "DDS)\n"
      "  --duration S               stop after S seconds (default: until SIGINT/SIGTERM)\n"
      "%s"
      "The viewer is a read-only participant (DDS Security role viewer): it never writes a topic.\n"
      "Exit status (docs/cli.md): 0 ok, 1 run-time failure (DDS, port), 2 bad option or value,\n"
      "3 bad input (cell, run folder, page folder).\n",
      vigil::wire::link_options_help().c_str());
}

std::filesystem::path exe_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : p.parent_path();
}

/// What the command line asks for.
struct ViewOptions {
  vigil::wire::LinkOptions link;
  vigil::viewer::ServerOptions server;
  std::string cell_dir, replay_dir, replay_root, web_dir;
};

/// The value of one of vigil-view's own options `a`; false after the message.
bool set_value(const std::string& a, const std::string& v, ViewOptions& o) {
  if (a == "--port") {
    const auto p = vigil::parse_int<std::uint16_t>(v, 0, 65535);
    if (!p) {
      std::fprintf(
          stderr, "vigil-view: %s\n",
          vigil::describe_number_error("--port", v, p.error(), "a TCP port in 0..65535").c_str());
      return false;
    }
    o.server.port = *p;
  } else if (a == "--duration") {
    const auto d = vigil::parse_double(v, 0.0, 1e9);
    if (!d) {
      std::fprintf(
          stderr, "vigil-view: %s\n",
          vigil::describe_number_error("--duration", v, d.error(), "seconds in [0, 1e9]").c_str());
      return false;
    }
    o.server.duration_s = *d;
  } else if (v.empty()) {
    std::fprintf(stderr, "vigil-view: %s: empty value\n", a.c_str());
    return false;
  } else if (a == "--bind") {
    o.server.bind_address = v;
  } else if (a == "--cell") {
    o.cell_dir = v;
  } else if (a == "--web") {
    o.web_dir = v;
  } else if (a == "--replay-root") {
    o.replay_root = v;
  } else {
    o.replay_dir = v;
  }
  return true;
}

/// An exit code when main must end now (0 after --help, 2 on a bad option).
std::optional<int> parse_options(const std::vector<std::string>& args, ViewOptions& o) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    }
    if (a.rfind("--link-", 0) == 0) {
      std::fprintf(stderr,
                   "vigil-view: %s: link impairment is for the controller and the watchdog, not "
                   "the viewer\n",
                   a.c_str());
      return 2;
    }
    auto used = vigil::wire::parse_link_option(args, i, o.link);
    if (!used) {
      std::fprintf(stderr, "vigil-view: %s\n", used.error().message.c_str());
      return 2;
    }
    if (*used > 0) {
      i += *used - 1;
      continue;
    }
    if (a != "--port" && a != "--bind" && a != "--cell" && a != "--web" && a != "--replay" &&
        a != "--replay-root" && a != "--duration") {
      std::fprintf(stderr, "vigil-view: unknown option '%s' (--help lists them)\n", a.c_str());
      return 2;
    }
    if (i + 1 >= args.size()) {
      std::fprintf(stderr, "vigil-view: %s: missing value\n", a.c_str());
      return 2;
    }
    if (!set_value(a, args[++i], o)) return 2;
  }
  return std::nullopt;
}

/// Replay options that exclude each other or the live link's; false after the message.
bool check_modes(const ViewOptions& o) {
  if (!o.replay_dir.empty() && !o.replay_root.empty()) {
    std::fprintf(stderr, "vigil-view: --replay and --replay-root exclude each other\n");
    return false;
  }
  if ((!o.replay_dir.empty() || !o.replay_root.empty()) &&
      (o.link.domain_set || !o.link.dds_config.empty())) {
    std::fprintf(stderr,
                 "vigil-view: %s reads run folders: --domain and --dds-config do not apply\n",
                 o.replay_dir.empty() ? "--replay-root" : "--replay");
    return false;
  }
  return true;
}

/// The page: built into <build>/share/vigil/web, installed into <prefix>/share/vigil/web.
/// False after the message when a file is missing.
bool find_page(const std::string& web_dir, vigil::viewer::ServedFiles& files) {
  namespace fs = std::filesystem;
  const fs::path web =
      web_dir.empty() ? exe_dir() / ".." / "share" / "vigil" / "web" : fs::path(web_dir);
  std::error_code ec;
  for (const char* f : {"index.html", "app.js"}) {
    if (!fs::is_regular_file(web / f, ec)) {
      std::fprintf(stderr,
                   "vigil-view: the page folder %s has no %s (build it with ./vigil build, or give "
                   "--web DIR)\n",
                   web.string().c_str(), f);
      return false;
    }
    files.files[std::string("/") + f] = fs::canonical(web / f, ec);
  }
  return true;
}

/// The feed of one run folder (replay) or of the live link; exit code 3 or 1 on failure.
int make_feed(const ViewOptions& o, const vigil::cell::CellModel& cell,
              const std::filesystem::path& cdir, std::unique_ptr<vigil::viewer::Feed>& feed) {
  if (!o.replay_dir.empty()) {
    auto f = vigil::viewer::make_replay_feed(o.replay_dir, cell);
    if (!f) {
      std::fprintf(stderr, "vigil-view: --replay %s: %s\n", o.replay_dir.c_str(),
                   f.error().message.c_str());
      return 3;
    }
    feed = std::move(*f);
    std::fprintf(stderr, "[vigil-view] replay of %s, cell %s\n", o.replay_dir.c_str(),
                 cdir.string().c_str());
    return 0;
  }
  std::string banner;
  auto f = vigil::viewer::make_live_feed(o.link, cell, banner);
  if (!f) {
    std::fprintf(stderr, "vigil-view: %s\n", f.error().message.c_str());
    return 1;
  }
  feed = std::move(*f);
  if (o.link.security.insecure)
    std::fprintf(stderr, "vigil-view: %s\n", vigil::wire::insecure_warning());
  std::fprintf(stderr, "[vigil-view] %s, cell %s\n", banner.c_str(), cdir.string().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const std::vector<std::string> args(argv + 1, argv + argc);
  ViewOptions o;
  if (const auto code = parse_options(args, o)) return *code;
  if (!check_modes(o)) return 2;
  vigil::viewer::ServedFiles files;
  if (!find_page(o.web_dir, files)) return 3;

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  if (!o.replay_root.empty()) {
    // Each run's cell is loaded when a page first opens the run (its controller.json, or --cell).
    auto catalog = vigil::viewer::make_replay_root(o.replay_root, o.cell_dir, files.files);
    if (!catalog) {
      std::fprintf(stderr, "vigil-view: --replay-root %s: %s\n", o.replay_root.c_str(),
                   catalog.error().message.c_str());
      return 3;
    }
    std::fprintf(stderr, "[vigil-view] replay root %s\n", o.replay_root.c_str());
    return vigil::viewer::serve(o.server, **catalog, g_stop);
  }
  std::error_code ec;
  if (o.cell_dir.empty() && !o.replay_dir.empty()) {
    const fs::path run_cell = vigil::viewer::run_cell_dir(o.replay_dir);
    if (!run_cell.empty() && fs::is_directory(run_cell, ec)) o.cell_dir = run_cell.string();
  }
  const fs::path cdir =
      o.cell_dir.empty() ? vigil::cell::reference_cell_dir() : fs::path(o.cell_dir);
  auto cell = vigil::cell::load_cell(cdir);
  if (!cell) {
    std::fprintf(stderr, "vigil-view: cell %s: %s\n", cdir.string().c_str(),
                 cell.error().message.c_str());
    return 3;
  }
  files.cell_json = vigil::viewer::cell_json(*cell, files.files).dump();
  std::unique_ptr<vigil::viewer::Feed> feed;
  if (const int code = make_feed(o, *cell, cdir, feed); code != 0) return code;
  return vigil::viewer::serve(o.server, *feed, files, g_stop);
}
