// Which Monitor vigil-watchdog runs. Until the collision logic is configured, a passive one:
// it never acts, so the link, heartbeats and report work on their own.
#include <nlohmann/json.hpp>

#include "vigil/watchdog/monitor.hpp"

namespace vigil::watchdog {
namespace {

class PassiveMonitor final : public Monitor {
 public:
  [[nodiscard]] const char* name() const noexcept override { return "passive"; }
  [[nodiscard]] Actions on_state(const wire::RobotState&, const link::LinkStats&, std::int64_t) noexcept override {
    ++samples_;
    return {};
  }
  void write_report(nlohmann::json& report) const override {
    report["monitor"] = {{"name", name()}, {"samples", samples_}};
  }

 private:
  std::uint64_t samples_ = 0;
};

}  // namespace

const char* to_string(MonitorError e) noexcept {
  switch (e) {
    case MonitorError::BadArgument: return "bad_argument";
    case MonitorError::LoadFailed: return "load_failed";
  }
  return "invalid";
}

Result<std::unique_ptr<Monitor>, Error<MonitorError>> make_monitor(std::span<const std::string> args) {
  if (!args.empty()) {
    return Error<MonitorError>{MonitorError::BadArgument, "unknown option '" + args.front() + "'"};
  }
  return std::unique_ptr<Monitor>(std::make_unique<PassiveMonitor>());
}

const char* monitor_usage() noexcept { return ""; }

}  // namespace vigil::watchdog
