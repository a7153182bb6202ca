// The cell fingerprint: what the watchdog's safety depends on changes it (kinematics, geometry,
// mesh content, thresholds), what it does not depend on does not (folder path, comments, the
// planner section).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "vigil/cell/fingerprint.hpp"
#include "vigil/test/source_dir.hpp"

namespace vigil::cell {
namespace {

namespace fs = std::filesystem;
const fs::path kReference = vigil::test::source_dir() / "common/cell/reference";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}
void replace_once(const fs::path& p, const std::string& from, const std::string& to) {
  std::string t = slurp(p);
  const auto at = t.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << p;
  t.replace(at, from.size(), to);
  write(p, t);
}

/// A copy of the reference cell (URDF, SRDF, params, meshes) in a fresh folder.
fs::path copy_reference(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vigil_fp_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d / "meshes");
  for (const char* f : {"cell.urdf", "cell.srdf", "params.yaml"})
    fs::copy_file(kReference / f, d / f);
  for (const auto& e : fs::directory_iterator(kReference / "meshes"))
    fs::copy_file(e.path(), d / "meshes" / e.path().filename());
  return d;
}

CellFingerprint fingerprint_of(const fs::path& dir) {
  auto cell = load_cell(dir);
  EXPECT_TRUE(cell.ok()) << (cell.ok() ? "" : cell.error().message);
  if (!cell.ok()) return {};
  auto f = cell_fingerprint(*cell, dir / "params.yaml");
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().message);
  return f.ok() ? *f : CellFingerprint{};
}

const CellFingerprint& reference_fingerprint() {
  static const CellFingerprint f = fingerprint_of(kReference);
  return f;
}

TEST(CellFingerprint, IsStableAndIndependentOfTheFolder) {
  const CellFingerprint a = reference_fingerprint();
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a.hex().size(), 64U);
  EXPECT_EQ(a.short_hex(), a.hex().substr(0, 16));
  EXPECT_EQ(fingerprint_of(kReference), a);              // same input, same value
  EXPECT_EQ(fingerprint_of(copy_reference("copy")), a);  // another path, same content
}

TEST(CellFingerprint, AnExtraBoxChangesIt) {
  const fs::path d = copy_reference("extra_box");
  replace_once(d / "cell.urdf", "</robot>",
               "  <link name=\"fixture\"><collision><origin xyz=\"0.5 0.3 0.2\"/>"
               "<geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>\n"
               "  <joint name=\"world_fixture\" type=\"fixed\"><parent link=\"world\"/><child "
               "link=\"fixture\"/></joint>\n"
               "</robot>");
  EXPECT_NE(fingerprint_of(d), reference_fingerprint());
}

TEST(CellFingerprint, AMovedObstacleChangesIt) {
  const fs::path d = copy_reference("moved");
  replace_once(d / "cell.urdf", "<origin xyz=\"0.15 -0.85 0.13\"",
               "<origin xyz=\"0.15 -0.84 0.13\"");
  EXPECT_NE(fingerprint_of(d), reference_fingerprint());
}

TEST(CellFingerprint, MeshContentNotItsNameCounts) {
  const fs::path d = copy_reference("mesh");
  std::string stl = slurp(d / "meshes/link2.stl");
  ASSERT_GT(stl.size(), 200U);
  stl[stl.size() - 10] = static_cast<char>(stl[stl.size() - 10] ^ 0x01);  // one bit of one vertex
  write(d / "meshes/link2.stl", stl);
  EXPECT_NE(fingerprint_of(d), reference_fingerprint());
}

TEST(CellFingerprint, ThresholdsAndControllerLimitsCount) {
  const fs::path d = copy_reference("threshold");
  replace_once(d / "params.yaml", "d_low_mm: 5 ", "d_low_mm: 6 ");
  EXPECT_NE(fingerprint_of(d), reference_fingerprint());
  const fs::path e = copy_reference("speed");
  replace_once(e / "params.yaml", "linear_speed_max_mm_s: 1000", "linear_speed_max_mm_s: 900");
  EXPECT_NE(fingerprint_of(e), reference_fingerprint());
}

TEST(CellFingerprint, CommentsLayoutAndThePlannerSectionDoNotCount) {
  const fs::path d = copy_reference("cosmetic");
  replace_once(d / "params.yaml", "# Parameters of the Vigil reference cell",
               "# A comment that changed");
  replace_once(d / "params.yaml", "  stop_margin_mm: 5 ", "  stop_margin_mm:    5 ");
  replace_once(d / "params.yaml", "  passes: 3 ", "  passes: 4 ");
  EXPECT_EQ(fingerprint_of(d), reference_fingerprint());
}

TEST(CellFingerprint, TheStartPoseAndTheYamlStyleDoNotCount) {
  // What vigil-scenario does for a scenario's start pose: a re-emitted copy with
  // controller.initial_joints_deg set (the watchdog keeps the base file).
  const fs::path d = copy_reference("start_pose");
  replace_once(d / "params.yaml", "  cycle_ms: 16 ",
               "  initial_joints_deg: [10, -90, 180, 0, 90, 0, 45]\n  cycle_ms: 16 ");
  replace_once(d / "params.yaml", "    - {a: probe, b: part, d_low_mm: 20, d_high_mm: 50}",
               "    - a: probe\n      b: part\n      d_low_mm: 20\n      d_high_mm: 50");
  EXPECT_EQ(fingerprint_of(d), reference_fingerprint());
}

TEST(CellFingerprint, NoParamsFileIsItsOwnValueAndABrokenOneAnError) {
  auto cell = load_cell(kReference);
  ASSERT_TRUE(cell.ok());
  auto none = cell_fingerprint(*cell, "");
  ASSERT_TRUE(none.ok());
  EXPECT_NE(*none, reference_fingerprint());
  const fs::path d = copy_reference("broken");
  write(d / "params.yaml", "watchdog: [unclosed\n");
  auto broken = cell_fingerprint(*cell, d / "params.yaml");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("params.yaml"), std::string::npos)
      << broken.error().message;
}

TEST(CellFingerprint, LabelKeepsTheTailOfALongPath) {
  const auto short_label = label_text(cell_label("/tmp/mycell"));
  EXPECT_EQ(short_label, "/tmp/mycell");
  const std::string long_dir = "/" + std::string(100, 'a') + "/the_end";
  const auto l = label_text(cell_label(long_dir));
  EXPECT_EQ(l.size(), kCellLabelChars - 1);
  EXPECT_EQ(l.substr(0, 3), "...");
  EXPECT_EQ(l.substr(l.size() - 8), "/the_end");
}

}  // namespace
}  // namespace vigil::cell
