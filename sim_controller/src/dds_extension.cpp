// vigil-controller's DDS options (--domain, --dds-config, --link-*, --no-dds) and the factory of
// its DdsHostLink: registered in link_extensions() (src/options.cpp).
#include "vigil/sim/dds_extension.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstdio>

#include "vigil/core/clock.hpp"
#include "vigil/impairment/impairment.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/sim/dds_host_link.hpp"

namespace vigil::sim {
namespace {

class DdsExtension final : public OptionExtension {
 public:
  [[nodiscard]] std::string help() const override {
    return wire::link_options_help() + wire::impairment_options_help() +
           "  --no-dds                   no DDS link (real time without a watchdog; supervision "
           "off)\n"
           "In real time the DDS link is on unless --no-dds or --heartbeat-script is given.\n";
  }
  Result<std::size_t, Error<OptionError>> parse(std::span<const std::string> args,
                                                std::size_t i) override {
    if (args[i] == "--no-dds") {
      no_dds_ = true;
      return std::size_t{1};
    }
    auto n = wire::parse_link_option(args, i, options_);
    if (!n) return Error<OptionError>{OptionError::BadValue, n.error().message};
    if (*n > 0) {
      link_flags_ = true;
      return *n;
    }
    auto impaired = wire::parse_impairment_option(args, i, plan_);
    if (!impaired) return Error<OptionError>{OptionError::BadValue, impaired.error().message};
    if (*impaired > 0) link_flags_ = true;
    return *impaired;
  }
  [[nodiscard]] Status<Error<OptionError>> validate(const Options& o) const override {
    if (o.virtual_time && link_flags_) {
      return Error<OptionError>{
          OptionError::Conflict,
          "--domain, --dds-config, --security, --insecure and --link-* need real time: "
          "--virtual-time runs without any network"};
    }
    if (no_dds_ && link_flags_) {
      return Error<OptionError>{
          OptionError::Conflict,
          "--no-dds cannot be combined with --domain, --dds-config, --security, --insecure or "
          "--link-*"};
    }
    return {};
  }
  Result<std::unique_ptr<HostLink>, Error<LinkError>> make_link(const LinkContext& ctx) override {
    active_ = false;
    if (ctx.options.virtual_time || no_dds_ || !ctx.options.heartbeat_script.empty()) {
      return std::unique_ptr<HostLink>{};
    }
    DdsHostLinkConfig cfg;
    cfg.link = options_;
    cfg.plan = plan_;
    cfg.publish_every_cycles = ctx.params.link.publish_every_cycles;
    cfg.heartbeat_period_ns = ctx.params.controller.heartbeat.nominal_period_ns;
    cfg.heartbeat_late_ns = ctx.params.controller.heartbeat.late_ns;
    cfg.heartbeat_lost_ns = ctx.params.controller.heartbeat.lost_ns;
    cfg.cell_fingerprint = ctx.cell_fingerprint;
    cfg.cell_label = ctx.cell_label;
    // Cyclone's receive threads (our listeners run on them) and the writer thread inherit the
    // creating thread's scheduling: with real time asked for, they get SCHED_FIFO one below the
    // loop, so other load on the machine cannot delay heartbeats on their way in. Best effort;
    // the loop's own set-up prints what it got.
    if (ctx.options.rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = ctx.options.rt_priority > 1 ? ctx.options.rt_priority - 1 : 1;
      (void)pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    }
    auto link = DdsHostLink::create(cfg, monotonic_ns());
    if (!link.ok()) return Error<LinkError>{LinkError::CreateFailed, link.error().message};
    std::fprintf(stderr, "vigil-controller: DDS domain %u, config: %s, state every %u cycle(s)\n",
                 cfg.link.domain_id, (*link)->dds_config().origin.c_str(),
                 cfg.publish_every_cycles);
    std::fprintf(stderr, "vigil-controller: %s\n",
                 wire::security_summary((*link)->security()).c_str());
    if (cfg.plan.active(wire::Direction::Tx) || cfg.plan.active(wire::Direction::Rx)) {
      std::fprintf(stderr, "vigil-controller: link impairment: %s\n",
                   wire::describe(cfg.plan).c_str());
    }
    active_ = true;
    return std::unique_ptr<HostLink>(std::move(link).value());
  }
  [[nodiscard]] bool provides_heartbeats() const override { return active_; }

 private:
  wire::LinkOptions options_{};
  wire::ImpairmentPlan plan_{};
  bool link_flags_ = false;
  bool no_dds_ = false;
  bool active_ = false;
};

}  // namespace

OptionExtension& dds_extension() {
  static DdsExtension e;
  return e;
}

}  // namespace vigil::sim
