// Both processes must model the same cell (docs/cell.md, "Cell fingerprint"): a controller on a
// copy of the reference cell with one extra box and a watchdog on the reference cell. The
// watchdog refuses to heartbeat, says why (both cells, both fingerprints) and exits 4; the
// controller never leaves standstill and says it waited for heartbeats. DDS domains 140..142.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "process.hpp"

namespace vigil::test {
namespace {

/// A copy of the reference cell (same meshes, params, programs), optionally with an extra box.
fs::path copy_cell(const std::string& name, bool extra_box) {
  const fs::path ref = source_dir() / "common/cell/reference";
  const fs::path d = scratch(name);
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy(ref, d, fs::copy_options::recursive);
  if (extra_box) {
    std::string urdf = slurp(d / "cell.urdf");
    const auto end = urdf.rfind("</robot>");
    urdf.insert(end,
                "  <link name=\"fixture\"><collision><origin xyz=\"0.45 0.35 0.15\"/>"
                "<geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>\n"
                "  <joint name=\"world_fixture\" type=\"fixed\"><parent link=\"world\"/>"
                "<child link=\"fixture\"/></joint>\n");
    std::ofstream(d / "cell.urdf", std::ios::trunc) << urdf;
  }
  return d;
}

std::vector<std::string> controller(int domain, const fs::path& cell, const fs::path& report) {
  return controller_args(domain, 4, report, {"--cell", cell.string()});
}

TEST(CellFingerprint, AWatchdogOnAnotherCellKeepsTheControllerAtStandstillAndSaysWhy) {
  const fs::path cell = copy_cell("mycell", true);
  const fs::path creport = scratch("mismatch_c.json"), clog = scratch("mismatch_c.log");
  const fs::path wreport = scratch("mismatch_w.json"), wlog = scratch("mismatch_w.log");
  Process c(bin("vigil-controller"), controller(140, cell, creport), clog);
  ASSERT_TRUE(wait_for_state(140)) << slurp(clog);
  Process w(
      bin("vigil-watchdog"),
      {"--domain", "140", "--duration", "6", "--rt-priority", "0", "--report", wreport.string()},
      wlog);
  EXPECT_EQ(w.wait(std::chrono::seconds(20)), 4) << slurp(wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(20)), 0) << slurp(clog);

  const std::string wtext = slurp(wlog);
  EXPECT_NE(wtext.find("CELL MISMATCH"), std::string::npos) << wtext;
  EXPECT_NE(wtext.find(cell.string()), std::string::npos) << "the controller's cell is not named:\n"
                                                          << wtext;
  // The watchdog's default cell: the reference cell of its data folder (build/share/vigil).
  EXPECT_NE(wtext.find("share/vigil/cell/reference"), std::string::npos)
      << "the watchdog's cell is not named:\n"
      << wtext;
  const auto wr = read_json(wreport);
  ASSERT_TRUE(wr.contains("cell_mismatch")) << wr.dump(2);
  ASSERT_TRUE(wr["cell_mismatch"].is_object()) << wr.dump(2);
  const std::string theirs = wr["cell_mismatch"]["controller_fingerprint"];
  const std::string ours = wr["cell"]["fingerprint"];
  EXPECT_EQ(theirs.size(), 64U);
  EXPECT_NE(theirs, ours);
  EXPECT_NE(wtext.find(theirs), std::string::npos);
  EXPECT_NE(wtext.find(ours), std::string::npos);
  EXPECT_EQ(wr["heartbeats_sent"].get<std::uint64_t>(), 0U)
      << "a heartbeat left for a cell it does not guard";

  const auto cr = read_json(creport);
  EXPECT_EQ(cr["heartbeats_received"].get<std::uint64_t>(), 0U);
  EXPECT_TRUE(cr["waited_for_heartbeats"].get<bool>()) << cr.dump(2);
  EXPECT_EQ(cr["instructions_done"].get<int>(), 0);
  EXPECT_EQ(cr["cell_dir"].get<std::string>(), cell.string());
  EXPECT_EQ(cr["cell_fingerprint"].get<std::string>(), theirs);
  // Standstill: the joints never left the home pose (SRDF: 0 -90 180 0 90 0, table 0).
  const std::vector<double> home = {0, -90, 180, 0, 90, 0, 0};
  const auto q = cr["final_joints_deg"];
  ASSERT_EQ(q.size(), home.size());
  for (std::size_t i = 0; i < home.size(); ++i)
    EXPECT_NEAR(q[i].get<double>(), home[i], 1e-9) << "joint " << i;
  const std::string ctext = slurp(clog);
  EXPECT_NE(ctext.find("waiting for heartbeats"), std::string::npos) << ctext;
  EXPECT_NE(ctext.find("WAITED FOR HEARTBEATS"), std::string::npos) << ctext;
  EXPECT_NE(ctext.find("ground truth contacts"), std::string::npos) << ctext;
}

TEST(CellFingerprint, TheSameCellInAnotherFolderIsAccepted) {
  const fs::path cell = copy_cell("samecell", false);
  const fs::path creport = scratch("match_c.json"), clog = scratch("match_c.log");
  const fs::path wreport = scratch("match_w.json"), wlog = scratch("match_w.log");
  Process c(bin("vigil-controller"), controller(141, cell, creport), clog);
  ASSERT_TRUE(wait_for_state(141)) << slurp(clog);
  Process w(bin("vigil-watchdog"), watchdog_args(141, 5, wreport, {"--cell", cell.string()}), wlog);
  ASSERT_EQ(c.wait(std::chrono::seconds(20)), 0) << slurp(clog);
  EXPECT_EQ(w.wait(std::chrono::seconds(20)), 0) << slurp(wlog);
  const auto wr = read_json(wreport);
  EXPECT_TRUE(wr["cell_mismatch"].is_null()) << wr.dump(2);
  EXPECT_GT(wr["heartbeats_sent"].get<std::uint64_t>(), 50U);
  const auto cr = read_json(creport);
  EXPECT_FALSE(cr["waited_for_heartbeats"].get<bool>());
  EXPECT_GT(cr["instructions_done"].get<int>(), 0)
      << "the program did not start with heartbeats on";
  EXPECT_EQ(cr["cell_fingerprint"], wr["cell"]["fingerprint"]);
}

TEST(CellFingerprint, TheStatusLineSaysHeartbeatsAreHeldUntilTheCellIsConfirmed) {
  // No controller on domain 142: the watchdog waits with its heartbeats held, and its live
  // line says so (it used to read like a normal start, "heartbeats 0").
  const fs::path wreport = scratch("held_w.json"), wlog = scratch("held_w.log");
  Process w(bin("vigil-watchdog"),
            {"--domain", "142", "--duration", "1.5", "--rt-priority", "0", "--status-interval",
             "0.1", "--report", wreport.string()},
            wlog);
  EXPECT_EQ(w.wait(std::chrono::seconds(20)), 0) << slurp(wlog);
  const std::string text = slurp(wlog);
  const auto wr = read_json(wreport);
  const std::string ours = wr["cell"]["fingerprint"];
  EXPECT_NE(text.find("no state yet, heartbeats HELD until the controller shows cell fingerprint " +
                      ours.substr(0, 16)),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("no state yet, heartbeats 0"), std::string::npos) << text;
  EXPECT_EQ(wr["heartbeats_sent"].get<std::uint64_t>(), 0U);
}

}  // namespace
}  // namespace vigil::test
