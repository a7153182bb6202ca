// Both processes over DDS with the watchdog's link impaired: a blind watchdog (it receives ~5 %
// of the states, its heartbeats flow) is slowed and stopped by the echo age; under bursty loss
// the e-stop also travels in every heartbeat. DDS domains 122..123 (docs/link.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "process.hpp"
#include "vigil/scenario/runner.hpp"
#include "vigil/scenario/scenario.hpp"

namespace vs = vigil::scenario;

namespace {

// The reference cell's supervision parameters (common/cell/reference/params.yaml).
constexpr double kLateMs = 100.0, kEchoLateMs = 400.0, kRampDownPerS = 4.0;
/// Documented bound (docs/firmware.md, "Echo age"): newest echoed state to standstill.
constexpr double kEchoBoundMs = kEchoLateMs + 1000.0 / kRampDownPerS + 100.0;

std::filesystem::path bin_dir() {
  const char* b = std::getenv("VIGIL_BIN_DIR");
  return b != nullptr ? b : "bin";
}

bool have_binaries() {
  return std::filesystem::exists(bin_dir() / "vigil-controller") &&
         std::filesystem::exists(bin_dir() / "vigil-watchdog") &&
         std::filesystem::exists(bin_dir() / "vigil-watchdog-impaired");
}

vs::Scenario one(const std::string& name) {
  auto r = vs::resolve(name, vs::default_battery_dir());
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() && !r->empty() ? r->front() : vs::Scenario{};
}

vs::RunOutcome run_with(vs::Scenario s, const std::vector<std::string>& watchdog_link, int domain) {
  s.watchdog_args.insert(s.watchdog_args.end(), watchdog_link.begin(), watchdog_link.end());
  vs::RunnerOptions o;
  o.bin_dir = bin_dir();
  o.out_dir =
      std::filesystem::temp_directory_path() / ("vigil-echo-test-" + std::to_string(::getpid()));
  o.domain_base = domain;
  o.domain_count = 1;
  o.quiet = true;
  vs::BatteryOptions b;
  b.without_watchdog = false;
  auto results = vs::run_battery({s}, o, b);
  EXPECT_EQ(results.size(), 1u);
  return results.empty() ? vs::RunOutcome{} : results.front().with;
}

}  // namespace

TEST(EchoLink, BlindWatchdogIsSlowedAndStoppedWhileItsHeartbeatsFlow) {
  if (!have_binaries()) GTEST_SKIP() << "vigil-controller / vigil-watchdog not built";
  const vs::RunOutcome r =
      run_with(one("scan-ok.full.clean"), {"--link-loss", "rx:0.95", "--link-seed", "5"}, 122);
  ASSERT_TRUE(r.ran) << r.failure;
  const auto& j = r.controller.raw;
  EXPECT_EQ(r.controller.contacts.value_or(1), 0u);
  EXPECT_GE(r.controller.degradations.value_or(0), 1u);
  // Heartbeats kept coming at about the state rate; the echo age is what stopped the robot.
  const double cycles = static_cast<double>(r.controller.cycles);
  EXPECT_GT(static_cast<double>(r.controller.heartbeats_received.value_or(0)), 0.3 * cycles / 2.0);
  ASSERT_TRUE(j.contains("echo_loss_to_standstill_ms"));
  ASSERT_TRUE(j["echo_loss_to_standstill_ms"].is_number()) << j.dump();
  const double echo_ms = j["echo_loss_to_standstill_ms"].get<double>();
  std::printf("blind watchdog: echo age at standstill %.0f ms (bound %.0f ms)\n", echo_ms,
              kEchoBoundMs);
  EXPECT_GT(echo_ms, kEchoLateMs);
  EXPECT_LE(echo_ms, kEchoBoundMs);
  EXPECT_TRUE(j["heartbeat_loss_to_standstill_ms"].is_null());
  // In the trace: the robot was held by the echo (supervision lost) with a heartbeat on time.
  const vigil::test::Trace t = vigil::test::read_trace(r.dir / "trace.csv");
  const int age = t.col("heartbeat_age_ms"), esup = t.col("echo_supervision"),
            stop = t.col("stop_reason"), moving = t.col("moving");
  ASSERT_TRUE(age >= 0 && esup >= 0 && stop >= 0 && moving >= 0);
  std::size_t held_blind = 0, slowed_blind = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const bool hb_on_time = t.num(i, age) <= kLateMs;
    if (hb_on_time && t.str(i, esup) == "lost" && t.str(i, stop) == "heartbeat_lost" &&
        t.str(i, moving) == "0") {
      ++held_blind;
    }
    if (hb_on_time && t.str(i, esup) == "late") ++slowed_blind;
  }
  EXPECT_GT(held_blind, 0u);
  EXPECT_GT(slowed_blind, 0u);
}

TEST(EchoLink, UnderBurstyLossTheEStopTravelsInTheHeartbeats) {
  if (!have_binaries()) GTEST_SKIP() << "vigil-controller / vigil-watchdog not built";
  const vs::RunOutcome r =
      run_with(one("jog-tool-part.full.clean"),
               {"--link-loss", "0.3", "--link-burst", "6", "--link-seed", "3"}, 123);
  ASSERT_TRUE(r.ran) << r.failure;
  const auto& j = r.controller.raw;
  EXPECT_EQ(r.controller.contacts.value_or(1), 0u) << j.dump();
  ASSERT_TRUE(j.contains("heartbeat_estops"));
  std::printf(
      "bursty loss: %llu heartbeats carried the e-stop, latch first from a heartbeat: %s, stop "
      "%s\n",
      static_cast<unsigned long long>(j["heartbeat_estops"].get<std::uint64_t>()),
      j["estop_from_heartbeat"].get<bool>() ? "yes" : "no", r.controller.stop_reason.c_str());
  // Under load a burst can outlast the heartbeat supervision first: the controller then stops
  // itself (heartbeat or echo lost) before the watchdog asks, which is safe but carries no
  // e-stop. Whenever the watchdog's e-stop stopped the robot, heartbeats carried it.
  if (r.controller.stop_reason == "estop_host") {
    EXPECT_GE(j["heartbeat_estops"].get<std::uint64_t>(), 1u) << j.dump();
    EXPECT_GE(r.watchdog.estops.value_or(0), 1u);
  } else {
    EXPECT_NE(r.controller.stop_reason.find("lost"), std::string::npos)
        << "stopped neither by the watchdog nor by the supervision: " << r.controller.stop_reason
        << "\n"
        << j.dump();
  }
}
