// The installed tree (docs/install.md): cmake --install into a temp prefix, the prefix copied
// elsewhere, then run with no VIGIL_* variable, a cwd of / and (where a private mount
// namespace is allowed) the source and build trees hidden under empty tmpfs mounts: the
// binaries must find the reference cell relative to themselves. Also: the systemd units pass
// systemd-analyze verify, and the Debian package (cpack) has the contents and maintainer
// scripts it should.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include "vigil/test/source_dir.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kBuild = VIGIL_BUILD_DIR;
const fs::path kSource = vigil::test::source_dir();

struct Ran {
  int rc = -1;
  std::string out;  ///< stdout and stderr
};

/// Runs a /bin/sh command line, output captured.
Ran sh(const std::string& cmd) {
  Ran r;
  std::FILE* p = ::popen(("(" + cmd + ") 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A fresh folder per test, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("vigil-install-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// cmake --install of the build tree into prefix; the output on failure.
::testing::AssertionResult install_into(const fs::path& prefix) {
  // Stripped: the same files, a fifth of the size to copy.
  const Ran r = sh("cmake --install " + q(kBuild) + " --strip --prefix " + q(prefix));
  if (r.rc != 0)
    return ::testing::AssertionFailure() << "cmake --install failed (" << r.rc << "):\n" << r.out;
  return ::testing::AssertionSuccess();
}

/// Runs cmd from / with an environment of PATH only (no VIGIL_*, no CYCLONEDDS_URI); with
/// hide_trees inside a private mount namespace where the source and build trees are empty
/// tmpfs mounts. The script goes to a file in dir (no quoting within quoting).
Ran isolated(const std::string& cmd, bool hide_trees, const fs::path& dir) {
  const fs::path script = dir / "isolated.sh";
  std::ofstream out(script);
  if (hide_trees)
    out << "mount -t tmpfs vigil-gone " << q(kBuild) << " && mount -t tmpfs vigil-gone "
        << q(kSource) << " || exit 99\n";
  out << "cd / && exec env -i PATH=/usr/bin:/bin " << cmd << "\n";
  out.close();
  return sh((hide_trees ? "unshare -m sh " : "sh ") + q(script));
}

/// Whether this process may make a private mount namespace (root where the container allows it).
bool can_hide_trees() { return sh("unshare -m true").rc == 0; }

/// Whether a private mount namespace can mount an overlay of / (writes into a tmpfs), for dpkg.
bool can_overlay_root(const fs::path& dir) {
  const fs::path p = dir / "overlay-probe";
  fs::create_directories(p);
  return sh("unshare -m sh -c " +
            q("mount -t tmpfs probe " + p.string() + " && mkdir " + p.string() + "/u " +
              p.string() + "/w " + p.string() +
              "/m && mount -t overlay overlay -o lowerdir=/,upperdir=" + p.string() +
              "/u,workdir=" + p.string() + "/w " + p.string() + "/m"))
             .rc == 0;
}

}  // namespace

TEST(InstallTree, LayoutOfThePrefix) {
  TempDir t;
  const fs::path p = t.path() / "prefix";
  ASSERT_TRUE(install_into(p));
  for (const char* f : {"bin/vigil-controller",
                        "bin/vigil-watchdog",
                        "bin/vigil-check",
                        "bin/vigil-scenario",
                        "bin/vigil-plan",
                        "share/vigil/cell/reference/cell.urdf",
                        "share/vigil/cell/reference/cell.srdf",
                        "share/vigil/cell/reference/params.yaml",
                        "share/vigil/cell/reference/meshes/link1.stl",
                        "share/vigil/cell/reference/programs/default.prg",
                        "share/vigil/cell/reference/pendant/jog_tour.pnd",
                        "share/vigil/security/make_dev_pki.sh",
                        "share/vigil/security/governance.xml.in",
                        "share/vigil/etc/watchdog.conf",
                        "share/vigil/etc/controller.conf",
                        "share/doc/vigil/README.md",
                        "share/doc/vigil/install.md",
                        "share/doc/vigil/cli.md",
                        "lib/systemd/system/vigil-watchdog.service",
                        "lib/systemd/system/vigil-controller.service"}) {
    EXPECT_TRUE(fs::is_regular_file(p / f)) << f;
  }
  EXPECT_FALSE(fs::is_symlink(p / "share/vigil/cell/reference"))
      << "a copy, not the build tree's link";
  EXPECT_FALSE(fs::is_empty(p / "share/vigil/cell/reference/scenarios"));
  // The units name the binaries of this prefix.
  EXPECT_NE(slurp(p / "lib/systemd/system/vigil-watchdog.service")
                .find("ExecStart=" + (p / "bin/vigil-watchdog").string()),
            std::string::npos);
  // No test tool, benchmark or generator is installed.
  for (const auto& e : fs::directory_iterator(p / "bin")) {
    const std::string n = e.path().filename().string();
    EXPECT_EQ(n.rfind("vigil-", 0), 0u) << n;
    EXPECT_NE(n, "vigil-attacker");
    EXPECT_NE(n, "vigil-cellgen");
    EXPECT_NE(n, "vigil-bench-merge");
    EXPECT_NE(n, "vigil-watchdog-impaired") << "the watchdog's harness build is never shipped";
  }
}

TEST(InstallTree, RunsFromACopiedPrefixWithTheTreesGone) {
  TempDir t;
  ASSERT_TRUE(install_into(t.path() / "prefix"));
  // Copied elsewhere and the original removed: nothing may point at the first prefix either.
  const fs::path p = t.path() / "moved" / "vigil 0.1";
  fs::create_directories(p.parent_path());
  ASSERT_EQ(sh("cp -a " + q(t.path() / "prefix") + " " + q(p)).rc, 0);
  fs::remove_all(t.path() / "prefix");
  const bool hide = can_hide_trees();
  if (!hide)
    std::printf("note: no private mount namespace here: the source and build trees stay visible\n");
  if (hide) {  // the hiding works: the source and build trees look empty (or absent) from inside
    const Ran ls = isolated("ls -A " + q(kSource) + " " + q(kBuild), true, t.path());
    EXPECT_EQ(ls.out.find("CMakeLists.txt"), std::string::npos) << ls.out;
    EXPECT_EQ(ls.out.find("CMakeCache.txt"), std::string::npos) << ls.out;
  }
  const fs::path cell = p / "share/vigil/cell/reference";

  const Ran clearance =
      isolated(q(p / "bin/vigil-check") + " clearance --joints home --json -", hide, t.path());
  ASSERT_EQ(clearance.rc, 0) << clearance.out;
  EXPECT_NE(clearance.out.find("\"cell_dir\": \"" + cell.string() + "\""), std::string::npos)
      << "the installed reference cell: " << clearance.out;

  const Ran program = isolated(
      q(p / "bin/vigil-check") + " program " + q(cell / "programs/default.prg"), hide, t.path());
  ASSERT_EQ(program.rc, 0) << program.out;

  const fs::path report = t.path() / "controller.json";
  const Ran controller =
      isolated(q(p / "bin/vigil-controller") + " --virtual-time --cycles 250 --report " + q(report),
               hide, t.path());
  ASSERT_EQ(controller.rc, 0) << controller.out;
  const auto j = nlohmann::json::parse(slurp(report), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << slurp(report);
  EXPECT_NE(j.dump().find(cell.string()), std::string::npos)
      << "the report names the installed cell: " << j.dump(1);

  // The default DDS Security folder is the prefix's, <prefix>/etc/vigil/security: missing at
  // first (the error names it), then made with the installed development PKI script. The
  // watchdog runs in a private network namespace (domain 176, docs/link.md), loopback only.
  const fs::path sec = p / "etc/vigil/security";
  const fs::path wd_report = t.path() / "watchdog.json";
  const fs::path wd_script = t.path() / "watchdog.sh";
  std::ofstream(wd_script) << "ip link set lo up && exec " << q(p / "bin/vigil-watchdog")
                           << " --domain 176 --duration 1 --quiet --rt-priority 0 --report "
                           << q(wd_report) << "\n";
  const std::string watchdog = "unshare -n sh " + q(wd_script);
  const Ran missing = isolated(watchdog, hide, t.path());
  EXPECT_EQ(missing.rc, 1) << missing.out;
  EXPECT_NE(missing.out.find(sec.string() + " (default): DDS Security folder does not exist"),
            std::string::npos)
      << missing.out;
  const Ran pki =
      isolated(q(p / "share/vigil/security/make_dev_pki.sh") + " " + q(sec), hide, t.path());
  ASSERT_EQ(pki.rc, 0) << pki.out;
  const Ran secured = isolated(watchdog, hide, t.path());
  ASSERT_EQ(secured.rc, 0) << secured.out;
  const auto w = nlohmann::json::parse(slurp(wd_report), nullptr, false);
  ASSERT_FALSE(w.is_discarded()) << slurp(wd_report);
  EXPECT_EQ(w["link"]["security"]["mode"], "secure") << w["link"].dump(1);
  EXPECT_EQ(w["link"]["security"]["dir"], sec.string()) << w["link"].dump(1);
  EXPECT_EQ(w["link"]["security"]["dir_origin"], "default") << w["link"].dump(1);
}

TEST(InstallTree, ABinaryWithoutItsDataFolderSaysSo) {
  TempDir t;
  ASSERT_TRUE(install_into(t.path() / "prefix"));
  const fs::path lonely = t.path() / "lonely/bin";
  fs::create_directories(lonely);
  fs::copy_file(t.path() / "prefix/bin/vigil-check", lonely / "vigil-check");
  const Ran r = isolated(q(lonely / "vigil-check") + " clearance --joints home", false, t.path());
  EXPECT_EQ(r.rc, 3) << r.out;  // bad input file (docs/cli.md)
  EXPECT_NE(r.out.find("data folder " + (t.path() / "lonely/share/vigil").string()),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("VIGIL_DATA_DIR"), std::string::npos) << r.out;
  // VIGIL_DATA_DIR points it at the installed data.
  const Ran fixed =
      sh("cd / && env -i PATH=/usr/bin:/bin VIGIL_DATA_DIR=" + q(t.path() / "prefix/share/vigil") +
         " " + q(lonely / "vigil-check") + " clearance --joints home");
  EXPECT_EQ(fixed.rc, 0) << fixed.out;
  // A VIGIL_DATA_DIR that does not exist is named in the error.
  const Ran wrong = sh("cd / && env -i PATH=/usr/bin:/bin VIGIL_DATA_DIR=/nonexistent/vigil " +
                       q(t.path() / "prefix/bin/vigil-controller") + " --virtual-time --cycles 10");
  EXPECT_EQ(wrong.rc, 3) << wrong.out;
  EXPECT_NE(wrong.out.find("/nonexistent/vigil (VIGIL_DATA_DIR) does not exist"), std::string::npos)
      << wrong.out;
}

TEST(SystemdUnits, VerifyAndServiceWatchdog) {
  if (sh("command -v systemd-analyze").rc != 0) {
    GTEST_SKIP()
        << "systemd-analyze is not installed (Debian package systemd; ./vigil deps installs it)";
  }
  TempDir t;
  const fs::path p = t.path() / "prefix";
  ASSERT_TRUE(install_into(p));
  for (const char* unit : {"vigil-watchdog.service", "vigil-controller.service"}) {
    const fs::path f = p / "lib/systemd/system" / unit;
    const Ran r = sh("systemd-analyze verify " + q(f));
    EXPECT_EQ(r.rc, 0) << unit << ":\n" << r.out;
    const std::string text = slurp(f);
    EXPECT_NE(text.find("\nRestart=on-failure\n"), std::string::npos) << unit;
    EXPECT_NE(text.find("\nEnvironmentFile=/etc/vigil/"), std::string::npos) << unit;
    EXPECT_NE(text.find("\nUser=vigil\n"), std::string::npos) << unit;
  }
  const std::string wd = slurp(p / "lib/systemd/system/vigil-watchdog.service");
  EXPECT_NE(wd.find("\nType=notify\n"), std::string::npos);
  EXPECT_NE(wd.find("\nWatchdogSec="), std::string::npos);
  // A unit with a mistake is caught (the check can fail).
  std::ofstream(t.path() / "broken.service")
      << "[Service]\nExecStart=relative/path\nRestart=sometimes\n";
  EXPECT_NE(sh("systemd-analyze verify " + q(t.path() / "broken.service")).rc, 0);
}

TEST(DebianPackage, ContentsAndMaintainerScripts) {
  TempDir t;
  const Ran made =
      sh("cpack -G DEB --config " + q(kBuild / "CPackConfig.cmake") + " -B " + q(t.path()));
  ASSERT_EQ(made.rc, 0) << made.out;
  fs::path deb;
  for (const auto& e : fs::directory_iterator(t.path()))
    if (e.path().extension() == ".deb") deb = e.path();
  ASSERT_FALSE(deb.empty()) << made.out;

  const Ran contents = sh("dpkg-deb -c " + q(deb));
  ASSERT_EQ(contents.rc, 0) << contents.out;
  for (const char* f :
       {"./usr/bin/vigil-watchdog", "./usr/bin/vigil-controller", "./usr/bin/vigil-check",
        "./usr/bin/vigil-scenario", "./usr/lib/systemd/system/vigil-watchdog.service",
        "./usr/lib/systemd/system/vigil-controller.service",
        "./usr/share/vigil/cell/reference/cell.urdf",
        "./usr/share/vigil/cell/reference/params.yaml",
        "./usr/share/vigil/cell/reference/meshes/link1.stl",
        "./usr/share/vigil/cell/reference/programs/default.prg",
        "./usr/share/vigil/etc/watchdog.conf", "./usr/share/vigil/security/make_dev_pki.sh",
        "./usr/share/doc/vigil/install.md"}) {
    EXPECT_NE(contents.out.find(std::string(f) + "\n"), std::string::npos) << f << "\n"
                                                                           << contents.out;
  }
  // Everything under /usr: /etc/vigil is made by the postinst, never shipped over a local edit.
  std::istringstream lines(contents.out);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find(" ./");
    ASSERT_NE(at, std::string::npos) << line;
    const std::string path = line.substr(at + 1);
    EXPECT_TRUE(path == "./" || path.rfind("./usr/", 0) == 0 || path == "./usr/") << path;
    EXPECT_EQ(path.find("vigil-watchdog-impaired"), std::string::npos) << "harness build: " << path;
  }

  const fs::path ctrl = t.path() / "control";
  ASSERT_EQ(sh("dpkg-deb -e " + q(deb) + " " + q(ctrl)).rc, 0);
  const std::string control = slurp(ctrl / "control");
  EXPECT_NE(control.find("Package: vigil\n"), std::string::npos) << control;
  EXPECT_NE(control.find("libc6"), std::string::npos)
      << "shlibdeps-derived dependencies: " << control;
  EXPECT_NE(control.find("libddsc0debian"), std::string::npos) << control;
  EXPECT_NE(control.find("adduser"), std::string::npos) << control;
  for (const char* s : {"postinst", "prerm", "postrm"}) {
    const fs::path f = ctrl / s;
    ASSERT_TRUE(fs::is_regular_file(f)) << s;
    EXPECT_NE(fs::status(f).permissions() & fs::perms::owner_exec, fs::perms::none) << s;
    const Ran syntax = sh("sh -n " + q(f));
    EXPECT_EQ(syntax.rc, 0) << s << ": " << syntax.out;
  }
  const std::string postinst = slurp(ctrl / "postinst");
  EXPECT_NE(postinst.find("adduser --system"), std::string::npos);
  EXPECT_NE(postinst.find("[ ! -e \"/etc/vigil/$f\" ]"), std::string::npos)
      << "never overwrites /etc/vigil";
  EXPECT_NE(slurp(ctrl / "prerm").find("systemctl stop vigil-watchdog.service"), std::string::npos);

  // The packaged unit starts /usr/bin/vigil-watchdog.
  const fs::path root = t.path() / "root";
  ASSERT_EQ(sh("dpkg-deb -x " + q(deb) + " " + q(root)).rc, 0);
  EXPECT_NE(slurp(root / "usr/lib/systemd/system/vigil-watchdog.service")
                .find("ExecStart=/usr/bin/vigil-watchdog "),
            std::string::npos);

  // The maintainer scripts under a real dpkg, without touching this machine: install, a local
  // edit, reinstall (the edit stays), remove (settings stay), purge (settings go, the keys'
  // folder stays), all inside a chroot onto an overlay of / whose writes land in a tmpfs, in
  // private mount and network namespaces (docs/install.md, "The package under a real dpkg").
  if (!can_overlay_root(t.path())) {
    std::printf("note: no private mount namespace with overlayfs here: dpkg -i not exercised\n");
    return;
  }
  const bool host_etc = fs::exists("/etc/vigil"), host_user = sh("getent passwd vigil").rc == 0;
  const fs::path ov = t.path() / "ov";
  fs::create_directories(ov);
  std::ofstream(t.path() / "in-chroot.sh")
      << "set -e\n"
         "dpkg -i /tmp/vigil.deb\n"
         "echo \"user: $(getent passwd vigil | cut -d: -f1,6,7)\"\n"
         "stat -c 'mode: %n %U:%G %a' /etc/vigil /etc/vigil/security /etc/vigil/watchdog.conf "
         "/etc/vigil/controller.conf\n"
         "echo 'VIGIL_DOMAIN=7' >> /etc/vigil/watchdog.conf\n"
         "dpkg -i /tmp/vigil.deb\n"
         "echo \"edit kept: $(grep -c '^VIGIL_DOMAIN=7$' /etc/vigil/watchdog.conf)\"\n"
         "dpkg -r vigil\n"
         "test -e /usr/bin/vigil-watchdog || echo 'binaries removed'\n"
         "test -e /etc/vigil/watchdog.conf && echo 'settings kept on remove'\n"
         "dpkg -P vigil\n"
         "test -e /etc/vigil/watchdog.conf || echo 'settings purged'\n"
         "test -d /etc/vigil/security && echo 'security folder kept'\n"
         "getent passwd vigil >/dev/null && echo 'user kept'\n";
  std::ofstream(t.path() / "dpkg.sh")
      << "set -e\nmount -t tmpfs vigil-dpkg " << q(ov) << "\nmkdir " << q(ov / "upper") << " "
      << q(ov / "work") << " " << q(ov / "root")
      << "\nmount -t overlay overlay -o lowerdir=/,upperdir=" << q(ov / "upper")
      << ",workdir=" << q(ov / "work") << " " << q(ov / "root") << "\ncp " << q(deb) << " "
      << q(ov / "root/tmp/vigil.deb") << "\ncp " << q(t.path() / "in-chroot.sh") << " "
      << q(ov / "root/tmp/in-chroot.sh") << "\nexec chroot " << q(ov / "root")
      << " /bin/sh /tmp/in-chroot.sh\n";
  const Ran dpkg = sh("unshare -m -n sh " + q(t.path() / "dpkg.sh"));
  ASSERT_EQ(dpkg.rc, 0) << dpkg.out;
  EXPECT_NE(dpkg.out.find("user: vigil:/var/lib/vigil:/usr/sbin/nologin"), std::string::npos)
      << dpkg.out;
  EXPECT_NE(dpkg.out.find("mode: /etc/vigil root:vigil 750"), std::string::npos) << dpkg.out;
  EXPECT_NE(dpkg.out.find("mode: /etc/vigil/security root:vigil 750"), std::string::npos)
      << dpkg.out;
  EXPECT_NE(dpkg.out.find("mode: /etc/vigil/watchdog.conf root:vigil 640"), std::string::npos)
      << dpkg.out;
  EXPECT_NE(dpkg.out.find("put this machine's DDS Security identity into /etc/vigil/security"),
            std::string::npos)
      << dpkg.out;
  EXPECT_NE(dpkg.out.find("edit kept: 1"), std::string::npos) << dpkg.out;
  for (const char* line : {"binaries removed", "settings kept on remove", "settings purged",
                           "security folder kept", "user kept"}) {
    EXPECT_NE(dpkg.out.find(line), std::string::npos) << line << "\n" << dpkg.out;
  }
  // Nothing of it reached this machine.
  EXPECT_EQ(fs::exists("/etc/vigil"), host_etc) << "the overlay leaked";
  EXPECT_EQ(sh("getent passwd vigil").rc == 0, host_user) << "the overlay leaked";
}
