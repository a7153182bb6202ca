// The watchdog's command line and its extension hook (command_line.hpp): the product build has
// no --link-*, the harness's impairment extension takes them and installs fault models, an
// extension's options and errors go through parse_options (docs/tools/vigil-watchdog.md).
#include <gtest/gtest.h>

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "vigil/watchdog/command_line.hpp"
#include "vigil/watchdog/impairment_extension.hpp"

namespace vw = vigil::watchdog;
namespace wire = vigil::wire;

namespace {

/// Takes "--fake N" (N must be "1"); configure() notes that it ran.
class FakeExtension final : public vw::RuntimeExtension {
 public:
  [[nodiscard]] std::string help() const override { return "  --fake N\n"; }
  vigil::Result<std::size_t, vigil::Error<vw::OptionError>> parse(std::span<const std::string> args,
                                                                  std::size_t i) override {
    if (args[i] != "--fake") return std::size_t{0};
    if (i + 1 >= args.size() || args[i + 1] != "1")
      return vigil::Error<vw::OptionError>{vw::OptionError::BadValue, "--fake: expected 1"};
    ++taken;
    return std::size_t{2};
  }
  void configure(vw::RuntimeOptions& options) override {
    configured = true;
    options.quiet = true;
  }
  int taken = 0;
  bool configured = false;
};

std::optional<int> parse(const std::vector<std::string>& args, vw::RuntimeOptions& o,
                         std::vector<vw::RuntimeExtension*> ext = {}) {
  return vw::parse_options(args, o, ext, "vigil-watchdog");
}

}  // namespace

TEST(WatchdogCommandLine, TheProductBuildRefusesTheLinkFlags) {
  const std::vector<std::vector<std::string>> refused = {
      {"--link-loss", "0.5"}, {"--link-seed=3"}, {"--link-timeline"}};
  for (const auto& args : refused) {
    vw::RuntimeOptions o;
    EXPECT_EQ(parse(args, o), 2) << args[0];
    EXPECT_FALSE(o.link.faults.any());
    EXPECT_TRUE(o.monitor_args.empty()) << "refused, not handed to the Monitor";
  }
  vw::RuntimeOptions o;
  EXPECT_EQ(parse({"--domain", "12", "--duration", "3", "--cell", "c"}, o), std::nullopt);
  EXPECT_EQ(o.link.link.domain_id, 12u);
  EXPECT_EQ(o.duration_s, 3.0);
  EXPECT_EQ(o.monitor_args, (std::vector<std::string>{"--cell", "c"}));
  EXPECT_FALSE(o.link.faults.any());
  EXPECT_EQ(o.link.faults.description, "none");
}

TEST(WatchdogCommandLine, AnExtensionTakesItsOptionsAndConfiguresTheRun) {
  FakeExtension fake;
  vw::RuntimeOptions o;
  EXPECT_EQ(parse({"--fake", "1", "--duration", "2", "--fake", "1"}, o, {&fake}), std::nullopt);
  EXPECT_EQ(fake.taken, 2);
  EXPECT_TRUE(fake.configured);
  EXPECT_TRUE(o.quiet);
  EXPECT_EQ(o.duration_s, 2.0);
  EXPECT_TRUE(o.monitor_args.empty());

  FakeExtension bad;
  vw::RuntimeOptions b;
  EXPECT_EQ(parse({"--fake", "2"}, b, {&bad}), 2);
  EXPECT_FALSE(bad.configured) << "no run after a bad option";
}

TEST(WatchdogCommandLine, TheImpairmentExtensionInstallsAModelPerImpairedDirection) {
  vw::ImpairmentExtension imp;
  vw::RuntimeOptions o;
  EXPECT_EQ(parse({"--link-loss", "rx:0.5", "--link-seed=9", "--quiet"}, o, {&imp}), std::nullopt);
  EXPECT_TRUE(o.quiet);
  ASSERT_TRUE(o.link.faults.any());
  EXPECT_EQ(o.link.faults[wire::Direction::Tx], nullptr) << "tx is left alone";
  EXPECT_NE(o.link.faults[wire::Direction::Rx], nullptr);
  EXPECT_EQ(o.link.faults.description, wire::describe(imp.plan()));
  EXPECT_NE(o.link.faults.description.find("loss 0.5"), std::string::npos);
  EXPECT_EQ(imp.plan().seed, 9u);
  EXPECT_NE(imp.help().find("--link-delay-ms"), std::string::npos);

  vw::ImpairmentExtension none;
  vw::RuntimeOptions clean;
  EXPECT_EQ(parse({"--duration", "1"}, clean, {&none}), std::nullopt);
  EXPECT_FALSE(clean.link.faults.any()) << "no flags: the product's pass-through link";
  EXPECT_EQ(clean.link.faults.description, "none");

  vw::ImpairmentExtension bad;
  vw::RuntimeOptions b;
  EXPECT_EQ(parse({"--link-loss", "2"}, b, {&bad}), 2);
}
