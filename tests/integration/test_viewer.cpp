// vigil-view in a real browser (docs/tools/vigil-view.md): controller, watchdog and viewer as
// processes on DDS domains 168..175, the page in headless Chromium driven over CDP. Checks
// from the page itself that the robot drawn follows the state, that the closest-pair text is
// shown and that a screenshot is not blank; then the same for --replay of a recorded run.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>

#include "cdp.hpp"
#include "process.hpp"

namespace vigil::test {
namespace {

/// The viewer's address from its log ("vigil-view: serving http://127.0.0.1:PORT/").
std::string viewer_url(const fs::path& log, double timeout_s) {
  const std::regex re("serving (http://127\\.0\\.0\\.1:[0-9]+/)");
  std::smatch m;
  for (int i = 0; i < static_cast<int>(timeout_s * 10); ++i) {
    const std::string text = slurp(log);
    if (std::regex_search(text, m, re)) return m[1];
    sleep_s(0.1);
  }
  return "";
}
unsigned short url_port(const std::string& url) {
  return static_cast<unsigned short>(std::stoi(url.substr(url.rfind(':') + 1)));
}

/// Whether the page drew state `seq` with exactly the joints `q` (read back from its scene graph).
bool drew(const nlohmann::json& drawn, std::uint32_t seq, const std::vector<double>& q) {
  for (const auto& d : drawn) {
    if (d["seq"].get<std::uint32_t>() != seq) continue;
    if (d["q"].size() < q.size()) return false;
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (std::abs(d["q"][j].get<double>() - q[j]) > 1e-12) return false;
    }
    return true;
  }
  return false;
}

void expect_not_blank(Browser& b, const fs::path& file) {
  const std::string png = b.screenshot();
  std::ofstream(file, std::ios::binary) << png;
  const long colours = distinct_colours(png);
  std::printf("screenshot %s: %ld distinct colours\n", file.c_str(), colours);
  // A blank or 2D-only page has a few dozen colours; the shaded 3D cell has thousands.
  EXPECT_GT(colours, 500) << "the screenshot looks blank: " << file;
}

TEST(Viewer, LivePageFollowsTheState) {
  const std::uint32_t domain = 168;
  const auto dir = scratch("viewer_live");
  fs::create_directories(dir);
  const std::string d = std::to_string(domain);
  const auto cell = source_dir() / "common/cell/reference";
  Process controller(bin("vigil-controller"),
                     {"--domain", d, "--duration", "60", "--rt-priority", "0", "--program",
                      (cell / "programs/scan_loop.prg").string()},
                     dir / "controller.log");
  Process watchdog(bin("vigil-watchdog"),
                   {"--domain", d, "--duration", "60", "--rt-priority", "0", "--quiet"},
                   dir / "watchdog.log");
  Process viewer(bin("vigil-view"), {"--domain", d, "--port", "0", "--duration", "60"},
                 dir / "viewer.log");
  const std::string url = viewer_url(dir / "viewer.log", 30);
  ASSERT_FALSE(url.empty()) << slurp(dir / "viewer.log");

  // The HTTP side on its own: the cell, bad requests.
  const std::string cell_reply = http_get(url_port(url), "/api/cell");
  ASSERT_EQ(cell_reply.substr(0, 4), "200\n");
  const auto cell_json = nlohmann::json::parse(cell_reply.substr(4));
  EXPECT_GE(cell_json["links"].size(), 10u);
  EXPECT_EQ(http_get(url_port(url), "/../../etc/passwd").substr(0, 4), "404\n");
  EXPECT_EQ(http_get(url_port(url), "/cell/mesh/99.stl").substr(0, 4), "404\n");

  Browser b(dir);
  b.navigate(url);
  ASSERT_TRUE(b.wait_for("window.vigil && window.vigil.ready && window.vigil.messages > 30", 60))
      << "page: "
      << b.eval(
             "window.vigil ? JSON.stringify({e: window.vigil.error, m: window.vigil.messages}) : "
             "'none'")
      << "\nviewer: " << slurp(dir / "viewer.log") << "\nwatchdog: " << slurp(dir / "watchdog.log");

  // The robot drawn follows the state: every state /api/state reports reaches the page with
  // the same joints, and every state the page drew is in its scene graph with exactly the
  // joints it received. (The page draws the newest sample per animation frame: on a loaded
  // machine with software WebGL it skips some, which is what a 31 Hz view should do.)
  int received = 0;
  std::vector<std::vector<double>> seen;
  for (int probe = 0; probe < 6; ++probe) {
    const auto api = b.eval("fetch('/api/state').then(r => r.json())");
    ASSERT_TRUE(api.contains("state")) << api.dump();
    const auto seq = api["state"]["seq"].get<std::uint32_t>();
    const auto q = api["state"]["q_rad"].get<std::vector<double>>();
    seen.push_back(q);
    ASSERT_TRUE(b.wait_for("window.vigil.seq >= " + std::to_string(seq), 10));
    if (drew(b.eval("window.vigil.received"), seq, q)) ++received;
    sleep_s(0.4);
  }
  EXPECT_GE(received, 5) << "states /api/state reported never reached the page";
  EXPECT_NE(seen.front(), seen.back()) << "the robot did not move during the probes";
  const auto drawn = b.eval("window.vigil.drawn");
  const auto got = b.eval("window.vigil.received");
  std::size_t matched = 0;
  std::set<std::uint32_t> drawn_seqs;
  for (const auto& d : drawn) {
    drawn_seqs.insert(d["seq"].get<std::uint32_t>());
    if (drew(got, d["seq"].get<std::uint32_t>(), d["q"].get<std::vector<double>>())) ++matched;
  }
  EXPECT_GE(drawn_seqs.size(), 5u) << "the page drew too few states";
  // Drawn entries older than the received ring cannot be matched: compare within it.
  const auto oldest = got.empty() ? 0u : got[0]["seq"].get<std::uint32_t>();
  std::size_t comparable = 0;
  for (const auto& d : drawn) comparable += d["seq"].get<std::uint32_t>() >= oldest;
  EXPECT_EQ(matched, comparable) << "a drawn robot pose is not the state's joints";
  // The scene graph's joints are the last drawn state's.
  const auto last = b.eval(
      "({q: window.vigil.sceneJoints(), d: window.vigil.drawn[window.vigil.drawn.length - 1]})");
  EXPECT_EQ(last["q"], last["d"]["q"]);

  // The closest pair, from the watchdog's diagnostics, in the panel.
  ASSERT_TRUE(b.wait_for("window.vigil.closestText.includes('(watchdog)')", 10))
      << b.eval("window.vigil.closestText");
  const std::string closest = b.eval("document.getElementById('closest').textContent");
  EXPECT_NE(closest.find(" mm now"), std::string::npos) << closest;
  EXPECT_NE(closest.find("<->"), std::string::npos) << closest;
  EXPECT_EQ(closest, b.eval("window.vigil.closestText").get<std::string>());
  // The predicted path and the pair's d_low / d_high bands (the program keeps the arm moving).
  ASSERT_TRUE(
      b.wait_for("window.vigil.pathPoints > 1 && / \\/ .* mm$/.test(window.vigil.bandsText)", 10))
      << b.eval("({p: window.vigil.pathPoints, b: window.vigil.bandsText})");

  // The update rate, as the page measures it (reported, not asserted: the machine is shared).
  const auto rate = b.eval("window.vigil.rate");
  std::printf(
      "page rate: %.1f messages/s, %.1f scene updates/s, %.1f animation frames/s, %.1f ms of "
      "script per busy frame\n",
      rate["messages_per_s"].get<double>(), rate["frames_per_s"].get<double>(),
      rate["animation_frames_per_s"].get<double>(), rate["work_ms"].get<double>());
  std::printf("WebGL: %s\n",
              b.eval("window.vigil.softwareRenderer || 'hardware'").get<std::string>().c_str());
  RecordProperty("messages_per_s", std::to_string(rate["messages_per_s"].get<double>()));
  RecordProperty("updates_per_s", std::to_string(rate["frames_per_s"].get<double>()));
  expect_not_blank(b, dir / "live.png");
  if (const char* keep = std::getenv("VIGIL_VIEW_SCREENSHOT"))
    fs::copy_file(dir / "live.png", keep, fs::copy_options::overwrite_existing);

  const auto status = nlohmann::json::parse(http_get(url_port(url), "/api/status").substr(4));
  EXPECT_EQ(status["rejected_states"], 0);
  EXPECT_EQ(status["rejected_diagnostics"], 0);
  EXPECT_GT(status["diagnostics"].get<int>(), 30);
}

TEST(Viewer, ReplayPlaysPausesAndSeeks) {
  const auto dir = scratch("viewer_replay");
  const auto run = dir / "run";
  fs::create_directories(run);
  const auto cell = source_dir() / "common/cell/reference";
  // A recorded run as the scenario runner records one: both processes with their traces.
  const std::string d = "169";
  Process controller(bin("vigil-controller"),
                     {"--domain", d, "--duration", "8", "--rt-priority", "0", "--trace",
                      (run / "trace.csv").string(), "--report", (run / "controller.json").string()},
                     dir / "controller.log");
  Process watchdog(bin("vigil-watchdog"),
                   {"--domain", d, "--duration", "9", "--rt-priority", "0", "--quiet", "--trace",
                    (run / "watchdog-trace.csv").string()},
                   dir / "watchdog.log");
  ASSERT_EQ(controller.wait(std::chrono::seconds(120)), 0) << slurp(dir / "controller.log");
  ASSERT_EQ(watchdog.wait(std::chrono::seconds(60)), 0) << slurp(dir / "watchdog.log");
  ASSERT_TRUE(fs::exists(run / "watchdog-trace.csv"));
  const Trace trace = read_trace(run / "trace.csv");
  ASSERT_GT(trace.rows.size(), 100u);

  Process viewer(bin("vigil-view"), {"--replay", run.string(), "--port", "0", "--duration", "60"},
                 dir / "viewer.log");
  const std::string url = viewer_url(dir / "viewer.log", 30);
  ASSERT_FALSE(url.empty()) << slurp(dir / "viewer.log");
  Browser b(dir);
  b.navigate(url);
  ASSERT_TRUE(b.wait_for("window.vigil && window.vigil.ready && window.vigil.messages > 10", 60))
      << slurp(dir / "viewer.log");
  EXPECT_EQ(b.eval("window.vigil.source"), "replay");

  // Pause, then the drawn state is a row of trace.csv, joints exactly as recorded. The server
  // answers a command by sending the shown state again with its new playing flag, and the
  // WebSocket keeps order: once the page has a message saying paused, every state sent before
  // the pause has arrived, and once the page has drawn that newest state, nothing moves. No fixed
  // wait, so a loaded machine (animation frames held back for seconds) cannot fool it.
  ASSERT_TRUE(b.wait_for("window.vigil.seq >= 1", 60)) << slurp(dir / "viewer.log");
  b.eval("window.vigil.command({cmd: 'pause'})");
  ASSERT_TRUE(b.wait_for("window.vigil.playing === false", 30))
      << "the pause was never acknowledged: " << b.eval("window.vigil.playing");
  ASSERT_TRUE(b.wait_for("window.vigil.seq === window.vigil.lastSeq", 30))
      << "drawn " << b.eval("window.vigil.seq") << ", received " << b.eval("window.vigil.lastSeq");
  const std::uint32_t seq = b.eval("window.vigil.seq").get<std::uint32_t>();
  sleep_s(1.0);
  EXPECT_EQ(b.eval("window.vigil.seq").get<std::uint32_t>(), seq)
      << "paused, yet the page kept moving";
  ASSERT_GE(seq, 1u);
  ASSERT_LE(seq, trace.rows.size());
  std::vector<double> q;
  for (int j = 1; j <= 7; ++j)
    q.push_back(trace.num(seq - 1, trace.col("q" + std::to_string(j) + "_deg")) * (M_PI / 180.0));
  EXPECT_TRUE(drew(b.eval("window.vigil.drawn"), seq, q)) << "seq " << seq;

  // Seek to 2.0 s: the page shows the row at 2.0 s.
  b.eval("window.vigil.command({cmd: 'seek', t_s: 2.0})");
  ASSERT_TRUE(b.wait_for("Math.abs(window.vigil.time_s - 2.0) < 0.02", 10))
      << b.eval("window.vigil.time_s");
  // The watchdog's pair from its trace (the watchdog ran), with its clearance.
  ASSERT_TRUE(b.wait_for("window.vigil.closestText.includes('(watchdog)')", 10))
      << b.eval("window.vigil.closestText");
  const std::string closest = b.eval("window.vigil.closestText");
  EXPECT_NE(closest.find(" mm now"), std::string::npos) << closest;
  // The predicted path and the bands, exactly as the watchdog published them live: the page
  // draws the path of the watchdog trace's row for the shown state (decimated, in mm) and that
  // row's closest pair with its d_low / d_high.
  const Trace wt = read_trace(run / "watchdog-trace.csv");
  ASSERT_GT(wt.rows.size(), 50u);
  ASSERT_GE(wt.col("path_tool_mm"), 0);
  // A moment the arm moves: the first row after 1 s whose path has several points.
  double t_moving = -1.0;
  for (std::size_t r = 0; r < wt.rows.size() && t_moving < 0; ++r) {
    if (wt.num(r, wt.col("time_s")) >= 1.0 &&
        wt.str(r, wt.col("path_tool_mm")).find(';') != std::string::npos &&
        !wt.str(r, wt.col("closest_pair")).empty()) {
      t_moving = wt.num(r, wt.col("time_s"));
    }
  }
  ASSERT_GT(t_moving, 0.0) << "the recorded run never moved";
  b.eval("window.vigil.command({cmd: 'seek', t_s: " + std::to_string(t_moving) + "})");
  ASSERT_TRUE(b.wait_for("Math.abs(window.vigil.time_s - " + std::to_string(t_moving) +
                             ") < 0.02 && window.vigil.pathPoints > 1",
                         10))
      << b.eval("({t: window.vigil.time_s, n: window.vigil.pathPoints})");
  const auto shown =
      b.eval("({t: window.vigil.time_s, path: window.vigil.path, bands: window.vigil.bandsText})");
  std::size_t row = 0;
  for (std::size_t r = 0; r < wt.rows.size(); ++r)
    if (wt.num(r, wt.col("time_s")) <= shown["t"].get<double>() + 1e-9) row = r;
  std::vector<std::array<double, 3>> points;
  {
    std::stringstream ss(wt.str(row, wt.col("path_tool_mm")));
    for (std::string pt; std::getline(ss, pt, ';');) {
      std::array<double, 3> x{};
      std::istringstream(pt) >> x[0] >> x[1] >> x[2];
      points.push_back(x);
    }
  }
  ASSERT_EQ(shown["path"].size(), points.size())
      << "row at " << wt.str(row, 0) << ": " << shown.dump();
  for (std::size_t k = 0; k < points.size(); ++k) {
    for (std::size_t c = 0; c < 3; ++c)
      EXPECT_NEAR(shown["path"][k][c].get<double>(), points[k][c] / 1e3, 1e-9) << k;
  }
  char bands[96];
  std::snprintf(bands, sizeof bands, "%.1f / %.1f mm", wt.num(row, wt.col("closest_d_low_mm")),
                wt.num(row, wt.col("closest_d_high_mm")));
  EXPECT_EQ(shown["bands"].get<std::string>(), bands) << wt.str(row, wt.col("closest_pair"));
  // A bad command is answered, never crashes the server.
  b.eval("window.vigil.command({cmd: 'warp'})");
  ASSERT_TRUE(b.wait_for("window.vigil.lastError.includes('unknown command')", 5));
  b.eval("window.vigil.command({cmd: 'seek'})");
  ASSERT_TRUE(
      b.wait_for("window.vigil.lastError === 'seek: t_s (a number of seconds) is missing'", 5))
      << b.eval("window.vigil.lastError");
  b.eval("window.vigil.command({cmd: 'play'})");
  ASSERT_TRUE(b.wait_for("window.vigil.time_s > 2.3", 20));
  expect_not_blank(b, dir / "replay.png");
  EXPECT_EQ(http_get(url_port(url), "/api/state").substr(0, 4), "200\n");
}

// --replay-root: a battery's output folder, every run in it; / lists them, /?run=NAME plays one.
TEST(Viewer, ReplayRootListsAndPlaysEveryRun) {
  const auto dir = scratch("viewer_root");
  const auto root = dir / "out";
  fs::remove_all(root);
  // Two recorded runs (virtual time: no DDS) laid out as the battery lays them out, one of them
  // with a name that needs URL encoding.
  for (const char* name : {"scan.full/with", "jog probe/with"}) {
    fs::create_directories(root / name);
    Process c(bin("vigil-controller"),
              {"--virtual-time", "--cycles", "400", "--trace", (root / name / "trace.csv").string(),
               "--report", (root / name / "controller.json").string()},
              dir / "controller.log");
    ASSERT_EQ(c.wait(std::chrono::seconds(120)), 0) << slurp(dir / "controller.log");
  }
  fs::create_directories(root / "scan.full" / "plots");  // not a run: no trace.csv
  Process viewer(bin("vigil-view"),
                 {"--replay-root", root.string(), "--port", "0", "--duration", "60"},
                 dir / "viewer.log");
  const std::string url = viewer_url(dir / "viewer.log", 30);
  ASSERT_FALSE(url.empty()) << slurp(dir / "viewer.log");
  const auto port = url_port(url);
  const std::string list = http_get(port, "/");
  ASSERT_EQ(list.substr(0, 4), "200\n") << list;
  EXPECT_NE(list.find("<a href=\"/?run=jog%20probe/with\">jog probe/with</a>"), std::string::npos)
      << list;
  EXPECT_NE(list.find("<a href=\"/?run=scan.full/with\">scan.full/with</a>"), std::string::npos)
      << list;
  EXPECT_EQ(list.find("plots"), std::string::npos) << list;
  const std::string unknown = http_get(port, "/api/state?run=nope/with");
  EXPECT_EQ(unknown.substr(0, 4), "404\n");
  EXPECT_NE(unknown.find("no run 'nope/with' in "), std::string::npos) << unknown;
  EXPECT_EQ(http_get(port, "/api/state?run=../../etc").substr(0, 4), "404\n");
  const std::string unnamed = http_get(port, "/api/state");
  EXPECT_EQ(unnamed, "404\nname a run: /?run=NAME (GET / lists them)\n") << "a run must be named";
  const std::string cell = http_get(port, "/api/cell?run=jog%20probe/with");
  ASSERT_EQ(cell.substr(0, 4), "200\n");
  const auto cell_json = nlohmann::json::parse(cell.substr(4));
  EXPECT_GE(cell_json["links"].size(), 10u);

  // The page plays the run it was opened for, with that run's joints.
  Browser b(dir);
  b.navigate(url + "?run=jog%20probe/with");
  ASSERT_TRUE(b.wait_for("window.vigil && window.vigil.ready && window.vigil.messages > 5", 60))
      << slurp(dir / "viewer.log");
  EXPECT_EQ(b.eval("window.vigil.run"), "jog probe/with");
  EXPECT_EQ(b.eval("window.vigil.source"), "replay");
  b.eval("window.vigil.command({cmd: 'pause'})");
  b.eval("window.vigil.command({cmd: 'seek', t_s: 1.0})");
  ASSERT_TRUE(b.wait_for("Math.abs(window.vigil.time_s - 1.0) < 0.02", 10))
      << b.eval("window.vigil.time_s");
  const Trace trace = read_trace(root / "jog probe/with/trace.csv");
  const auto seq = b.eval("window.vigil.seq").get<std::uint32_t>();
  ASSERT_GE(seq, 1u);
  ASSERT_LE(seq, trace.rows.size());
  std::vector<double> q;
  for (int j = 1; j <= 7; ++j)
    q.push_back(trace.num(seq - 1, trace.col("q" + std::to_string(j) + "_deg")) * (M_PI / 180.0));
  EXPECT_TRUE(drew(b.eval("window.vigil.drawn"), seq, q)) << "seq " << seq;
  // The other run plays on its own feed: its state is its own first row, not the paused one.
  const std::string other = http_get(port, "/api/state?run=scan.full/with");
  ASSERT_EQ(other.substr(0, 4), "200\n") << other;
  const auto status =
      nlohmann::json::parse(http_get(port, "/api/status?run=jog%20probe/with").substr(4));
  EXPECT_EQ(status["source"], "replay");
  EXPECT_FALSE(status["replay"]["playing"].get<bool>());
}

TEST(Viewer, BadInputIsAClearErrorAndExitCode) {
  const auto dir = scratch("viewer_bad");
  fs::create_directories(dir / "empty");
  {
    Process v(bin("vigil-view"), {"--replay", (dir / "empty").string(), "--port", "0"},
              dir / "a.log");
    EXPECT_EQ(v.wait(std::chrono::seconds(30)), 3);
    EXPECT_NE(slurp(dir / "a.log").find("no trace.csv"), std::string::npos) << slurp(dir / "a.log");
  }
  {
    std::ofstream(dir / "empty" / "trace.csv") << "cycle,time_s,q1_deg,q1_cmd_deg\n0,0,abc,0\n";
    Process v(bin("vigil-view"), {"--replay", (dir / "empty").string(), "--port", "0"},
              dir / "b.log");
    EXPECT_EQ(v.wait(std::chrono::seconds(30)), 3);
    EXPECT_NE(slurp(dir / "b.log").find("q1_deg"), std::string::npos) << slurp(dir / "b.log");
  }
  {
    Process v(bin("vigil-view"), {"--replay-root", (dir / "empty").string(), "--port", "0"},
              dir / "e.log");
    EXPECT_EQ(v.wait(std::chrono::seconds(30)), 3) << slurp(dir / "e.log");
    EXPECT_NE(slurp(dir / "e.log").find("no run folder"), std::string::npos)
        << slurp(dir / "e.log");
  }
  {
    // A watchdog trace whose path cell is not points: the row and column are named.
    fs::create_directories(dir / "badpath");
    Process c(
        bin("vigil-controller"),
        {"--virtual-time", "--cycles", "50", "--trace", (dir / "badpath" / "trace.csv").string()},
        dir / "controller.log");
    ASSERT_EQ(c.wait(std::chrono::seconds(60)), 0) << slurp(dir / "controller.log");
    std::ofstream(dir / "badpath" / "watchdog-trace.csv")
        << "time_s,seq,mode,worst_pair,cause,cause_pair,now_clearance_mm,closing_clearance_mm,"
           "predicted_clearance_mm,"
           "stop_horizon_s,beep_level,estop,speed_request,speed_pct,path_tool_mm,pair_now_mm,pair_"
           "predicted_mm,"
           "pair_d_low_mm,pair_d_high_mm,closest_pair,closest_now_mm,closest_predicted_mm,closest_"
           "d_low_mm,"
           "closest_d_high_mm\n0,1,AUTO,,,,5,,5,0.2,0,0,0,100,1 2 3;4 "
           "5,nan,nan,nan,nan,,nan,nan,nan,nan\n";
    Process v(bin("vigil-view"), {"--replay", (dir / "badpath").string(), "--port", "0"},
              dir / "f.log");
    EXPECT_EQ(v.wait(std::chrono::seconds(30)), 3);
    EXPECT_NE(slurp(dir / "f.log").find("data row 1, column 'path_tool_mm': point 2 '4 5'"),
              std::string::npos)
        << slurp(dir / "f.log");
  }
  {
    Process v(bin("vigil-view"), {"--port", "70000"}, dir / "c.log");
    EXPECT_EQ(v.wait(std::chrono::seconds(30)), 2);
  }
  {
    Process v(bin("vigil-view"), {"--link-loss", "0.5"}, dir / "d.log");
    EXPECT_EQ(v.wait(std::chrono::seconds(30)), 2);
  }
}

}  // namespace
}  // namespace vigil::test
