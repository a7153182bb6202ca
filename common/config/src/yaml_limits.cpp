// The event pass behind check_yaml_limits: counts nodes and depth, stops at the first excess.
#include "vigil/config/yaml_limits.hpp"

#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/parser.h>

#include "vigil/core/limits.hpp"
#include "vigil/core/text_file.hpp"

namespace vigil::config {
namespace {

std::string at(const std::string& origin, const YAML::Mark& m) {
  if (m.line < 0) return origin;
  return origin + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

/// Thrown out of the parser to stop it at the first node past a limit.
struct LimitHit {
  std::string message;
};

class Counter final : public YAML::EventHandler {
 public:
  explicit Counter(const std::string& origin) : origin_(origin) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    open(m);
  }
  void OnSequenceEnd() override { --depth_; }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    open(m);
  }
  void OnMapEnd() override { --depth_; }

 private:
  void node(const YAML::Mark& m) {
    if (++nodes_ > kMaxYamlNodes) {
      throw LimitHit{at(origin_, m) +
                     ": more than kMaxYamlNodes = " + std::to_string(kMaxYamlNodes) +
                     " YAML nodes (scalars, lists, mappings) in one file"};
    }
  }
  void open(const YAML::Mark& m) {
    node(m);
    if (++depth_ > kMaxYamlDepth) {
      throw LimitHit{at(origin_, m) + ": YAML nested deeper than kMaxYamlDepth = " +
                     std::to_string(kMaxYamlDepth) + " levels"};
    }
  }
  const std::string& origin_;
  std::size_t nodes_ = 0;
  std::size_t depth_ = 0;
};

}  // namespace

Status<ConfigErrorInfo> check_yaml_limits(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  Counter counter(origin);
  try {
    YAML::Parser parser(in);
    while (parser.HandleNextDocument(counter)) {
    }
  } catch (const LimitHit& e) {
    return ConfigErrorInfo{ConfigError::OutOfRange, e.message};
  } catch (const YAML::Exception& e) {
    return ConfigErrorInfo{ConfigError::Syntax, at(origin, e.mark) + ": " + e.msg};
  }
  return {};
}

ConfigResult<std::string> read_config_file(const std::filesystem::path& file) {
  auto r = read_text_file(file, kMaxParamsFileBytes);
  if (!r) return ConfigErrorInfo{ConfigError::FileNotFound, r.error().message};
  return std::move(r).value();
}

}  // namespace vigil::config
