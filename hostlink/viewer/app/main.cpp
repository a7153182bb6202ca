// vigil-view: the cell live in a browser, or a scenario run replayed (docs/tools/vigil-view.md).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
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

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> args(argv + 1, argv + argc);
  vigil::wire::LinkOptions link;
  vigil::viewer::ServerOptions sopt;
  std::string cell_dir, replay_dir, replay_root, web_dir;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    }
    std::string err;
    const int used = vigil::wire::parse_link_option(args, i, link, err);
    if (used < 0) {
      std::fprintf(stderr, "vigil-view: %s\n", err.c_str());
      return 2;
    }
    if (used > 0) {
      if (args[i].rfind("--link-", 0) == 0) {
        std::fprintf(stderr,
                     "vigil-view: %s: link impairment is for the controller and the watchdog, not "
                     "the viewer\n",
                     args[i].c_str());
        return 2;
      }
      i += static_cast<std::size_t>(used) - 1;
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
    const std::string& v = args[++i];
    if (a == "--port") {
      const auto p = vigil::parse_int<std::uint16_t>(v, 0, 65535);
      if (!p) {
        std::fprintf(
            stderr, "vigil-view: %s\n",
            vigil::describe_number_error("--port", v, p.error(), "a TCP port in 0..65535").c_str());
        return 2;
      }
      sopt.port = *p;
    } else if (a == "--duration") {
      const auto d = vigil::parse_double(v, 0.0, 1e9);
      if (!d) {
        std::fprintf(stderr, "vigil-view: %s\n",
                     vigil::describe_number_error("--duration", v, d.error(), "seconds in [0, 1e9]")
                         .c_str());
        return 2;
      }
      sopt.duration_s = *d;
    } else if (v.empty()) {
      std::fprintf(stderr, "vigil-view: %s: empty value\n", a.c_str());
      return 2;
    } else if (a == "--bind") {
      sopt.bind_address = v;
    } else if (a == "--cell") {
      cell_dir = v;
    } else if (a == "--web") {
      web_dir = v;
    } else if (a == "--replay-root") {
      replay_root = v;
    } else {
      replay_dir = v;
    }
  }
  if (!replay_dir.empty() && !replay_root.empty()) {
    std::fprintf(stderr, "vigil-view: --replay and --replay-root exclude each other\n");
    return 2;
  }
  if ((!replay_dir.empty() || !replay_root.empty()) &&
      (link.domain_set || !link.dds_config.empty())) {
    std::fprintf(stderr,
                 "vigil-view: %s reads run folders: --domain and --dds-config do not apply\n",
                 replay_dir.empty() ? "--replay-root" : "--replay");
    return 2;
  }

  // The page: built into <build>/share/vigil/web, installed into <prefix>/share/vigil/web.
  const fs::path web =
      web_dir.empty() ? exe_dir() / ".." / "share" / "vigil" / "web" : fs::path(web_dir);
  vigil::viewer::ServedFiles files;
  std::error_code ec;
  for (const char* f : {"index.html", "app.js"}) {
    if (!fs::is_regular_file(web / f, ec)) {
      std::fprintf(stderr,
                   "vigil-view: the page folder %s has no %s (build it with ./vigil build, or give "
                   "--web DIR)\n",
                   web.string().c_str(), f);
      return 3;
    }
    files.files[std::string("/") + f] = fs::canonical(web / f, ec);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  if (!replay_root.empty()) {
    // Each run's cell is loaded when a page first opens the run (its controller.json, or --cell).
    auto catalog = vigil::viewer::make_replay_root(replay_root, cell_dir, files.files);
    if (!catalog) {
      std::fprintf(stderr, "vigil-view: --replay-root %s: %s\n", replay_root.c_str(),
                   catalog.error().message.c_str());
      return 3;
    }
    std::fprintf(stderr, "[vigil-view] replay root %s\n", replay_root.c_str());
    return vigil::viewer::serve(sopt, **catalog, g_stop);
  }
  if (cell_dir.empty() && !replay_dir.empty()) {
    const fs::path run_cell = vigil::viewer::run_cell_dir(replay_dir);
    if (!run_cell.empty() && fs::is_directory(run_cell, ec)) cell_dir = run_cell.string();
  }
  const fs::path cdir = cell_dir.empty() ? vigil::cell::reference_cell_dir() : fs::path(cell_dir);
  auto cell = vigil::cell::load_cell(cdir);
  if (!cell) {
    std::fprintf(stderr, "vigil-view: cell %s: %s\n", cdir.string().c_str(),
                 cell.error().message.c_str());
    return 3;
  }
  files.cell_json = vigil::viewer::cell_json(*cell, files.files).dump();

  std::unique_ptr<vigil::viewer::Feed> feed;
  if (!replay_dir.empty()) {
    auto f = vigil::viewer::make_replay_feed(replay_dir, *cell);
    if (!f) {
      std::fprintf(stderr, "vigil-view: --replay %s: %s\n", replay_dir.c_str(),
                   f.error().message.c_str());
      return 3;
    }
    feed = std::move(*f);
    std::fprintf(stderr, "[vigil-view] replay of %s, cell %s\n", replay_dir.c_str(),
                 cdir.string().c_str());
  } else {
    std::string banner;
    auto f = vigil::viewer::make_live_feed(link, *cell, banner);
    if (!f) {
      std::fprintf(stderr, "vigil-view: %s\n", f.error().message.c_str());
      return 1;
    }
    feed = std::move(*f);
    if (link.security.insecure)
      std::fprintf(stderr, "vigil-view: %s\n", vigil::wire::insecure_warning());
    std::fprintf(stderr, "[vigil-view] %s, cell %s\n", banner.c_str(), cdir.string().c_str());
  }
  return vigil::viewer::serve(sopt, *feed, files, g_stop);
}
