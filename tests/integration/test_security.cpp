// DDS Security end to end (docs/security.md): the secure pair works; a plain participant and the
// read-only role cannot reach the robot; missing, expired and wrong-CA certificates stop the
// executables with the file named, before the controller moves. DDS domains 100..109.
#include <gtest/gtest.h>

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <algorithm>
#include <cstdio>

#include "process.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/scenario/runner.hpp"
#include "vigil/wire/security.hpp"

using namespace vigil::test;
namespace wire = vigil::wire;

namespace {

constexpr std::chrono::seconds kExitTimeout{30};

/// A throw-away PKI made with the shipped script (same layout as the default folder).
fs::path make_pki(const std::string& name) {
  const fs::path dir = scratch(name);
  fs::remove_all(dir);
  const std::string cmd = (source_dir() / "common/wire/security/make_dev_pki.sh").string() +
                          " --force '" + dir.string() + "' 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return dir;
}

/// Writes a certificate for CN=<cn> signed by dir/ca.key, valid [now + from_s, now + to_s],
/// with a fresh P-256 key, over dir/<file>.pem and dir/<file>.key.
bool write_certificate(const fs::path& dir, const std::string& file, const std::string& cn,
                       long from_s, long to_s) {
  bool ok = false;
  FILE* f = std::fopen((dir / "ca.key").c_str(), "r");
  EVP_PKEY* ca_key = f ? PEM_read_PrivateKey(f, nullptr, nullptr, nullptr) : nullptr;
  if (f) std::fclose(f);
  f = std::fopen((dir / "ca.pem").c_str(), "r");
  X509* ca = f ? PEM_read_X509(f, nullptr, nullptr, nullptr) : nullptr;
  if (f) std::fclose(f);
  EVP_PKEY* key = EVP_EC_gen("P-256");
  X509* x = X509_new();
  if (ca_key && ca && key && x) {
    X509_set_version(x, 2);
    ASN1_INTEGER_set(X509_get_serialNumber(x), 4242);
    X509_gmtime_adj(X509_getm_notBefore(x), from_s);
    X509_gmtime_adj(X509_getm_notAfter(x), to_s);
    X509_NAME* n = X509_get_subject_name(x);
    X509_NAME_add_entry_by_txt(n, "O", MBSTRING_ASC,
                               reinterpret_cast<const unsigned char*>("Vigil development PKI"), -1,
                               -1, 0);
    X509_NAME_add_entry_by_txt(n, "CN", MBSTRING_ASC,
                               reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
    X509_set_issuer_name(x, X509_get_subject_name(ca));
    X509_set_pubkey(x, key);
    if (X509_sign(x, ca_key, EVP_sha256()) > 0) {
      FILE* c = std::fopen((dir / (file + ".pem")).c_str(), "w");
      FILE* k = std::fopen((dir / (file + ".key")).c_str(), "w");
      ok = c && k && PEM_write_X509(c, x) == 1 &&
           PEM_write_PrivateKey(k, key, nullptr, nullptr, 0, nullptr, nullptr) == 1;
      if (c) std::fclose(c);
      if (k) std::fclose(k);
    }
  }
  X509_free(x);
  EVP_PKEY_free(key);
  X509_free(ca);
  EVP_PKEY_free(ca_key);
  return ok;
}

wire::DdsConfig loopback() {
  ::unsetenv("CYCLONEDDS_URI");
  auto c = wire::resolve_config("");
  EXPECT_TRUE(c.ok());
  return *c;
}

/// The executable refuses `dir` before doing anything: non-zero exit, the file named in its
/// output, no report (its loop never ran, so nothing moved).
void expect_refused(const std::string& exe, int domain, const fs::path& dir,
                    const std::string& file, const std::string& tag) {
  const fs::path report = scratch(tag + ".json"), log = scratch(tag + ".log");
  fs::remove(report);
  const auto args = exe == "vigil-controller"
                        ? controller_args(domain, 3, report, {"--security", dir.string()})
                        : watchdog_args(domain, 3, report, {"--security", dir.string()});
  Process p(bin(exe), args, log);
  const int rc = p.wait(kExitTimeout);
  const std::string out = slurp(log);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find((dir / file).string()), std::string::npos)
      << "the message names " << file << ":\n"
      << out;
  EXPECT_FALSE(fs::exists(report)) << exe << " ran its loop with bad credentials";
}

}  // namespace

TEST(SecurityConfig, DefaultFolderValidatesForEveryRole) {
  for (auto role :
       {wire::SecurityRole::Controller, wire::SecurityRole::Watchdog, wire::SecurityRole::Viewer}) {
    auto s = wire::resolve_security({}, role);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_TRUE(s->enabled);
    EXPECT_EQ(fs::path(s->certificate).filename(), std::string(wire::to_string(role)) + ".pem");
  }
  auto insecure = wire::resolve_security({"", true}, wire::SecurityRole::Controller);
  ASSERT_TRUE(insecure.ok());
  EXPECT_FALSE(insecure->enabled);
  auto both = wire::resolve_security({"/x", true}, wire::SecurityRole::Controller);
  ASSERT_FALSE(both.ok());
  EXPECT_EQ(both.error().code, wire::SecurityError::Conflict);
}

TEST(SecurityConfig, OptionsParseSecurityAndInsecure) {
  const std::vector<std::string> args = {"--security",  "/etc/vigil",   "--insecure",
                                         "--security=", "--insecure=1", "--security"};
  wire::LinkOptions o;
  auto dir = wire::parse_link_option(args, 0, o);
  ASSERT_TRUE(dir.ok());
  EXPECT_EQ(*dir, 2u);
  EXPECT_EQ(o.security.dir, "/etc/vigil");
  auto insecure = wire::parse_link_option(args, 2, o);
  ASSERT_TRUE(insecure.ok());
  EXPECT_EQ(*insecure, 1u);
  EXPECT_TRUE(o.security.insecure);
  auto empty = wire::parse_link_option(args, 3, o);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, wire::LinkOptionError::BadValue);
  EXPECT_EQ(empty.error().message, "--security: empty folder name");
  auto valued = wire::parse_link_option(args, 4, o);
  ASSERT_FALSE(valued.ok());
  EXPECT_EQ(valued.error().code, wire::LinkOptionError::UnexpectedValue);
  EXPECT_EQ(valued.error().message, "--insecure takes no value");
  auto missing = wire::parse_link_option(args, 5, o);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, wire::LinkOptionError::MissingValue);
  EXPECT_EQ(missing.error().message, "--security: missing value");
}

TEST(SecurityConfig, ScenarioRunnerPassesSecurityToBothProcesses) {
  vigil::scenario::Scenario s;
  vigil::scenario::RunnerOptions o;
  o.bin_dir = "/bin";
  const auto has = [](const std::vector<std::string>& a, const std::vector<std::string>& seq) {
    return std::search(a.begin(), a.end(), seq.begin(), seq.end()) != a.end();
  };
  o.security_dir = "/etc/vigil";
  EXPECT_TRUE(has(vigil::scenario::controller_command(s, o, "/tmp", "", "", true, 100),
                  {"--security", "/etc/vigil"}));
  EXPECT_TRUE(has(vigil::scenario::watchdog_command(s, o, "/tmp", 100, 1.0, "w"),
                  {"--security", "/etc/vigil"}));
  o.security_dir.clear();
  o.insecure = true;
  EXPECT_TRUE(
      has(vigil::scenario::controller_command(s, o, "/tmp", "", "", true, 100), {"--insecure"}));
  EXPECT_TRUE(has(vigil::scenario::watchdog_command(s, o, "/tmp", 100, 1.0, "w"), {"--insecure"}));
  // The no-watchdog baseline has no network at all: nothing to pass.
  EXPECT_FALSE(
      has(vigil::scenario::controller_command(s, o, "/tmp", "", "", false, 100), {"--insecure"}));
}

TEST(SecurityConfig, EveryErrorNamesItsFile) {
  const fs::path dir = make_pki("pki_errors");
  auto ok = wire::resolve_security({dir.string(), false}, wire::SecurityRole::Watchdog);
  ASSERT_TRUE(ok.ok()) << ok.error().message;

  auto none =
      wire::resolve_security({(dir / "nope").string(), false}, wire::SecurityRole::Watchdog);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, wire::SecurityError::NoFolder);

  const auto expect = [&](wire::SecurityError code, const std::string& file) {
    auto r = wire::resolve_security({dir.string(), false}, wire::SecurityRole::Watchdog);
    ASSERT_FALSE(r.ok()) << file;
    EXPECT_EQ(r.error().code, code) << r.error().message;
    EXPECT_NE(r.error().message.find((dir / file).string()), std::string::npos)
        << r.error().message;
  };
  fs::rename(dir / "watchdog.key", dir / "k");
  expect(wire::SecurityError::MissingFile, "watchdog.key");
  fs::copy_file(dir / "viewer.key", dir / "watchdog.key");
  expect(wire::SecurityError::BadKey, "watchdog.key");  // another role's key
  fs::remove(dir / "watchdog.key");
  fs::rename(dir / "k", dir / "watchdog.key");

  fs::copy_file(dir / "governance.p7s", dir / "g");
  fs::copy_file(dir / "governance.xml", dir / "governance.p7s",
                fs::copy_options::overwrite_existing);
  expect(wire::SecurityError::BadSignature, "governance.p7s");  // not signed at all
  fs::rename(dir / "g", dir / "governance.p7s");

  ASSERT_TRUE(write_certificate(dir, "watchdog", "vigil-watchdog", -2 * 86400, -86400));
  expect(wire::SecurityError::Expired, "watchdog.pem");
  ASSERT_TRUE(write_certificate(dir, "watchdog", "vigil-watchdog", 86400, 2 * 86400));
  expect(wire::SecurityError::NotYetValid, "watchdog.pem");

  ASSERT_TRUE(write_certificate(dir, "watchdog", "vigil-watchdog", -60, 86400));  // valid again
  ASSERT_TRUE(wire::resolve_security({dir.string(), false}, wire::SecurityRole::Watchdog).ok());

  const fs::path other = make_pki("pki_errors_other_ca");
  fs::copy_file(dir / "watchdog.pem", dir / "w.pem");
  fs::copy_file(dir / "watchdog.key", dir / "w.key");
  fs::copy_file(other / "watchdog.pem", dir / "watchdog.pem", fs::copy_options::overwrite_existing);
  fs::copy_file(other / "watchdog.key", dir / "watchdog.key", fs::copy_options::overwrite_existing);
  expect(wire::SecurityError::WrongCa, "watchdog.pem");
  fs::rename(dir / "w.pem", dir / "watchdog.pem");
  fs::rename(dir / "w.key", dir / "watchdog.key");

  fs::copy_file(dir / "permissions.p7s", dir / "p");
  fs::copy_file(other / "permissions.p7s", dir / "permissions.p7s",
                fs::copy_options::overwrite_existing);
  expect(wire::SecurityError::BadSignature, "permissions.p7s");  // signed by another CA
  fs::rename(dir / "p", dir / "permissions.p7s");
  // A separate permissions CA file takes precedence over ca.pem: here the wrong one.
  fs::copy_file(other / "ca.pem", dir / "permissions_ca.pem");
  expect(wire::SecurityError::BadSignature, "governance.p7s");
  fs::remove(dir / "permissions_ca.pem");
  EXPECT_TRUE(wire::resolve_security({dir.string(), false}, wire::SecurityRole::Watchdog).ok());
}

TEST(SecurityProcesses, BadCredentialsStopBothExecutablesBeforeTheyRun) {
  // Missing certificate.
  const fs::path missing = make_pki("pki_missing");
  fs::remove(missing / "controller.pem");
  expect_refused("vigil-controller", 100, missing, "controller.pem", "missing_c");
  // Expired certificate.
  const fs::path expired = make_pki("pki_expired");
  ASSERT_TRUE(write_certificate(expired, "controller", "vigil-controller", -2 * 86400, -60));
  expect_refused("vigil-controller", 100, expired, "controller.pem", "expired_c");
  ASSERT_TRUE(write_certificate(expired, "watchdog", "vigil-watchdog", -2 * 86400, -60));
  expect_refused("vigil-watchdog", 100, expired, "watchdog.pem", "expired_w");
  // Signed by another CA.
  const fs::path wrong = make_pki("pki_wrong_ca");
  const fs::path other = make_pki("pki_wrong_ca_other");
  fs::copy_file(other / "controller.pem", wrong / "controller.pem",
                fs::copy_options::overwrite_existing);
  fs::copy_file(other / "controller.key", wrong / "controller.key",
                fs::copy_options::overwrite_existing);
  expect_refused("vigil-controller", 100, wrong, "controller.pem", "wrong_c");
}

TEST(SecurityProcesses, CycloneRefusalBecomesAClearError) {
  // Files that pass our checks but that Cyclone's access control refuses: a valid identity
  // whose subject has no grant in permissions.p7s.
  const fs::path dir = make_pki("pki_no_grant");
  ASSERT_TRUE(write_certificate(dir, "controller", "vigil-intruder", -60, 86400));
  const fs::path report = scratch("nogrant.json"), log = scratch("nogrant.log");
  Process c(bin("vigil-controller"), controller_args(101, 3, report, {"--security", dir.string()}),
            log);
  const int rc = c.wait(kExitTimeout);
  const std::string out = slurp(log);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("security plugins refused"), std::string::npos) << out;
  EXPECT_NE(out.find((dir / "permissions.p7s").string()), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(report));
}

TEST(SecurityProcesses, SecurePairExchangesStateAndHeartbeats) {
  const int domain = 102;
  const fs::path creport = scratch("pair_c.json"), wreport = scratch("pair_w.json");
  Process c(bin("vigil-controller"), controller_args(domain, 6, creport), scratch("pair_c.log"));
  Process w(bin("vigil-watchdog"), watchdog_args(domain, 8, wreport), scratch("pair_w.log"));
  ASSERT_GE(c.wait(std::chrono::seconds(60)), 0) << slurp(scratch("pair_c.log"));
  w.wait(std::chrono::seconds(20));
  const auto cj = read_json(creport);
  const auto wj = read_json(wreport);
  ASSERT_TRUE(cj.contains("link")) << slurp(scratch("pair_c.log"));
  EXPECT_EQ(cj["link"]["security"]["mode"], "secure");
  EXPECT_EQ(cj["link"]["security"]["role"], "controller");
  EXPECT_GT(cj["link"]["heartbeats_taken"].get<double>(), 20) << cj["link"].dump();
  ASSERT_TRUE(wj.contains("link")) << slurp(scratch("pair_w.log"));
  EXPECT_EQ(wj["link"]["security"]["mode"], "secure");
  EXPECT_GT(wj["states_received"].get<double>(), 20);
}

TEST(SecurityProcesses, PlainParticipantGetsNothingAndDeliversNothing) {
  const int domain = 103;
  const fs::path creport = scratch("plain_c.json");
  Process c(bin("vigil-controller"), controller_args(domain, 5, creport), scratch("plain_c.log"));
  // A secure viewer sees the controller's states: the controller is up and publishing.
  ASSERT_TRUE(wait_for_state(domain)) << slurp(scratch("plain_c.log"));

  auto p = wire::Participant::create(domain, loopback());  // no credentials
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto st = wire::Topic::create(*p, &vigil_wire_RobotState_desc, wire::kStateTopic);
  auto ht = wire::Topic::create(*p, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic);
  ASSERT_TRUE(st.ok() && ht.ok());
  auto r = wire::Reader<vigil_wire_RobotState>::create(*p, *st, wire::TopicQos{false, 8, 0});
  auto hw = wire::Writer<vigil_wire_Heartbeat>::create(*p, *ht, wire::TopicQos{false, 1, 0});
  ASSERT_TRUE(r.ok() && hw.ok());
  int states = 0;
  vigil_wire_Heartbeat hb{};
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < end) {
    ++hb.seq;
    (void)hw->write(hb);
    vigil_wire_RobotState s[8];
    dds_sample_info_t info[8];
    const auto t = r->take(s, info, 8);
    for (int i = 0; t.ok() && i < t.rc; ++i) states += info[i].valid_data ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(16));
  }
  EXPECT_EQ(states, 0) << "a participant without credentials read the robot's state";
  EXPECT_EQ(r->matched_writers(), 0);
  EXPECT_EQ(hw->matched_readers(), 0);
  ASSERT_GE(c.wait(std::chrono::seconds(60)), 0);
  const auto cj = read_json(creport);
  ASSERT_TRUE(cj.contains("link"));
  EXPECT_EQ(cj["link"]["heartbeats_taken"], 0) << "forged heartbeats reached the controller";
  EXPECT_EQ(cj["link"]["rx"]["offered"], 0) << "nothing at all may arrive from it";
}

TEST(SecurityProcesses, PlainParticipantCannotFeedASecureWatchdog) {
  const int domain = 106;
  const fs::path wreport = scratch("plain_w.json");
  Process w(bin("vigil-watchdog"), watchdog_args(domain, 4, wreport), scratch("plain_w.log"));
  auto p = wire::Participant::create(domain, loopback());  // no credentials
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto st = wire::Topic::create(*p, &vigil_wire_RobotState_desc, wire::kStateTopic);
  auto ht = wire::Topic::create(*p, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic);
  ASSERT_TRUE(st.ok() && ht.ok());
  auto sw = wire::Writer<vigil_wire_RobotState>::create(*p, *st, wire::TopicQos{false, 1, 0});
  auto hr = wire::Reader<vigil_wire_Heartbeat>::create(*p, *ht, wire::TopicQos{false, 8, 0});
  ASSERT_TRUE(sw.ok() && hr.ok());
  vigil_wire_RobotState s{};
  int heartbeats = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < end) {
    ++s.seq;
    (void)sw->write(s);
    vigil_wire_Heartbeat h[8];
    dds_sample_info_t info[8];
    const auto t = hr->take(h, info, 8);
    for (int i = 0; t.ok() && i < t.rc; ++i) heartbeats += info[i].valid_data ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(32));
  }
  EXPECT_EQ(heartbeats, 0) << "a participant without credentials read the watchdog's heartbeats";
  EXPECT_EQ(sw->matched_readers(), 0);
  ASSERT_GE(w.wait(std::chrono::seconds(30)), 0);
  const auto wj = read_json(wreport);
  ASSERT_TRUE(wj.contains("link")) << slurp(scratch("plain_w.log"));
  EXPECT_EQ(wj["states_received"], 0) << "forged states reached the watchdog";
  EXPECT_EQ(wj["link"]["rx"]["offered"], 0);
  EXPECT_TRUE(wj["discovery_ms"]["first_state"].is_null());
}

TEST(SecurityProcesses, InsecureControllerWarnsAndReportsIt) {
  // The same plain participant does see an --insecure controller: the difference is security.
  const int domain = 104;
  const fs::path creport = scratch("insecure_c.json"), log = scratch("insecure_c.log");
  Process c(bin("vigil-controller"), controller_args(domain, 4, creport, {"--insecure"}), log);
  auto p = wire::Participant::create(domain, loopback());
  ASSERT_TRUE(p.ok());
  auto st = wire::Topic::create(*p, &vigil_wire_RobotState_desc, wire::kStateTopic);
  ASSERT_TRUE(st.ok());
  auto r = wire::Reader<vigil_wire_RobotState>::create(*p, *st, wire::TopicQos{false, 8, 0});
  ASSERT_TRUE(r.ok());
  int states = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (states == 0 && std::chrono::steady_clock::now() < end) {
    vigil_wire_RobotState s[8];
    dds_sample_info_t info[8];
    const auto t = r->take(s, info, 8);
    for (int i = 0; t.ok() && i < t.rc; ++i) states += info[i].valid_data ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GT(states, 0);
  ASSERT_GE(c.wait(std::chrono::seconds(60)), 0);
  EXPECT_NE(slurp(log).find("DDS Security is OFF"), std::string::npos) << slurp(log);
  const auto cj = read_json(creport);
  ASSERT_TRUE(cj.contains("link"));
  EXPECT_EQ(cj["link"]["security"]["mode"], "insecure");
}

TEST(SecurityProcesses, ViewerReadsStateButMayNotWriteCommands) {
  const int domain = 105;
  Process c(bin("vigil-controller"), controller_args(domain, 4, scratch("viewer_c.json")),
            scratch("viewer_c.log"));
  ASSERT_TRUE(wait_for_state(domain)) << "the viewer role reads vigil_state";
  auto sec = wire::resolve_security({}, wire::SecurityRole::Viewer);
  ASSERT_TRUE(sec.ok()) << sec.error().message;
  auto p = wire::Participant::create(domain, loopback(), *sec);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_TRUE(p->secure());
  const wire::TopicQos q{true, 4, 0};
  auto ht = wire::Topic::create(*p, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic);
  auto rt = wire::Topic::create(*p, &vigil_wire_Request_desc, wire::kRequestTopic);
  auto mt = wire::Topic::create(*p, &vigil_wire_MotionInstruction_desc, wire::kMotionTopic);
  auto st = wire::Topic::create(*p, &vigil_wire_RobotState_desc, wire::kStateTopic);
  ASSERT_TRUE(ht.ok() && rt.ok() && mt.ok() && st.ok());
  auto hw = wire::Writer<vigil_wire_Heartbeat>::create(*p, *ht, q);
  auto rw = wire::Writer<vigil_wire_Request>::create(*p, *rt, q);
  auto mw = wire::Writer<vigil_wire_MotionInstruction>::create(*p, *mt, q);
  auto sw = wire::Writer<vigil_wire_RobotState>::create(*p, *st, q);
  ASSERT_FALSE(hw.ok());
  ASSERT_FALSE(rw.ok());
  ASSERT_FALSE(mw.ok());
  ASSERT_FALSE(sw.ok());
  EXPECT_EQ(hw.error().code, wire::DdsError::NotAllowedBySecurity) << hw.error().message;
  EXPECT_EQ(rw.error().code, wire::DdsError::NotAllowedBySecurity) << rw.error().message;
  EXPECT_EQ(mw.error().code, wire::DdsError::NotAllowedBySecurity) << mw.error().message;
  auto sr = wire::Reader<vigil_wire_RobotState>::create(*p, *st, wire::TopicQos{false, 1, 0});
  EXPECT_TRUE(sr.ok()) << sr.error().message;
}
