// Scenario files (docs/formats/scenario.md): strict YAML reading and matrix expansion.
#include "vigil/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/yaml_limits.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/core/text_file.hpp"

namespace vigil::scenario {

const char* to_string(ScenarioError e) noexcept {
  switch (e) {
    case ScenarioError::FileNotFound:
      return "file not found";
    case ScenarioError::Parse:
      return "YAML syntax error";
    case ScenarioError::Field:
      return "invalid field";
    case ScenarioError::Template:
      return "template error";
    case ScenarioError::NotFound:
      return "no such scenario";
    case ScenarioError::Io:
      return "I/O error";
  }
  return "unknown";
}

const char* to_string(LinkSide s) noexcept {
  switch (s) {
    case LinkSide::Watchdog:
      return "watchdog";
    case LinkSide::Controller:
      return "controller";
    case LinkSide::Both:
      return "both";
  }
  return "unknown";
}

const char* to_string(LinkDirection d) noexcept {
  switch (d) {
    case LinkDirection::Both:
      return "both";
    case LinkDirection::Tx:
      return "tx";
    case LinkDirection::Rx:
      return "rx";
  }
  return "unknown";
}

const char* to_string(FaultTarget t) noexcept {
  switch (t) {
    case FaultTarget::Watchdog:
      return "watchdog";
    case FaultTarget::Controller:
      return "controller";
  }
  return "unknown";
}

const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::Kill:
      return "kill";
    case FaultKind::Stop:
      return "stop";
    case FaultKind::Cont:
      return "cont";
    case FaultKind::Restart:
      return "restart";
  }
  return "unknown";
}

bool LinkSettings::impaired() const noexcept {
  return delay_ms > 0.0 || jitter_ms > 0.0 || loss > 0.0 || burst > 1.0 || !outages.empty() ||
         !timeline.empty();
}

std::string Scenario::baseline_key() const {
  std::ostringstream k;
  k << file.string() << '|' << input_template.string() << '|' << params_file.string() << '|'
    << cell_dir.string() << '|' << duration_s << '|';
  for (const auto& [n, v] : vars) k << n << '=' << v << ';';
  for (const auto& a : controller_args) k << a << ' ';
  for (double q : initial_joints_deg) k << q << ',';
  return k.str();
}

const std::map<std::string, LinkSettings>& builtin_link_profiles() {
  static const std::map<std::string, LinkSettings> profiles = [] {
    std::map<std::string, LinkSettings> m;
    m["clean"] = LinkSettings{};
    LinkSettings d50;
    d50.delay_ms = 50.0;
    m["delay50"] = d50;
    LinkSettings d100;
    d100.delay_ms = 100.0;
    m["delay100"] = d100;
    LinkSettings jl;
    jl.delay_ms = 10.0;
    jl.jitter_ms = 20.0;
    jl.loss = 0.05;
    m["jitter_loss"] = jl;
    // The watchdog sees about one state in twenty while its heartbeats flow untouched.
    LinkSettings blind;
    blind.loss = 0.95;
    blind.direction = LinkDirection::Rx;
    m["blind"] = blind;
    // Gilbert loss in both directions of the watchdog: 20 % in bursts of 4 on average ...
    LinkSettings bursty;
    bursty.loss = 0.2;
    bursty.burst = 4.0;
    m["bursty"] = bursty;
    // ... and 30 % in bursts of 8 (the top of the range issue 11 asks to survive).
    LinkSettings heavy;
    heavy.loss = 0.3;
    heavy.burst = 8.0;
    m["bursty_heavy"] = heavy;
    return m;
  }();
  return profiles;
}

namespace {

using Err = ScenarioErr;

std::string where(const std::filesystem::path& file, const YAML::Node& n) {
  const auto m = n.Mark();
  return file.string() + ":" + (m.line >= 0 ? std::to_string(m.line + 1) : std::string("?"));
}

struct Reader {
  std::filesystem::path file;
  std::string error;

  bool fail(const YAML::Node& n, const std::string& why) {
    if (error.empty()) error = where(file, n) + ": " + why;
    return false;
  }

  bool check_keys(const YAML::Node& map, const std::set<std::string>& allowed,
                  const std::string& what) {
    if (!map.IsMap()) return fail(map, what + " must be a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (allowed.count(key) == 0) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        return fail(kv.first, "unknown key '" + key + "' in " + what + " (known: " + list + ")");
      }
    }
    return true;
  }

  bool number(const YAML::Node& n, const std::string& key, double lo, double hi, double& out) {
    if (!n.IsScalar()) return fail(n, "'" + key + "' must be a number");
    const auto v = parse_double(n.Scalar());
    if (!v)
      return fail(n, "'" + key + "' must be a number, got '" + n.Scalar() + "' (" +
                         to_string(v.error()) + ")");
    out = *v;
    if (!std::isfinite(out) || out < lo || out > hi) {
      std::ostringstream s;
      s << "'" << key << "' = " << n.Scalar() << " is out of range [" << lo << ", " << hi << "]";
      return fail(n, s.str());
    }
    return true;
  }

  bool text(const YAML::Node& n, const std::string& key, std::string& out) {
    if (!n.IsScalar()) return fail(n, "'" + key + "' must be a string");
    out = n.Scalar();
    return true;
  }

  bool boolean(const YAML::Node& n, const std::string& key, bool& out) {
    if (!n.IsScalar()) return fail(n, "'" + key + "' must be true or false");
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      return fail(n, "'" + key + "' must be true or false, got '" + n.Scalar() + "'");
    }
    return true;
  }

  bool strings(const YAML::Node& n, const std::string& key, std::vector<std::string>& out) {
    if (!n.IsSequence()) return fail(n, "'" + key + "' must be a list of strings");
    for (const auto& e : n) {
      if (!e.IsScalar()) return fail(e, "'" + key + "' must be a list of strings");
      out.push_back(e.Scalar());
    }
    return true;
  }

  std::filesystem::path relative(const std::string& p) const {
    const std::filesystem::path path(p);
    return path.is_absolute() ? path : (file.parent_path() / path).lexically_normal();
  }

  bool existing(const YAML::Node& n, const std::string& key, std::filesystem::path& out) {
    std::string s;
    if (!text(n, key, s)) return false;
    out = relative(s);
    std::error_code ec;
    if (!std::filesystem::exists(out, ec))
      return fail(n, "'" + key + "': " + out.string() + " does not exist");
    return true;
  }

  bool link(const YAML::Node& n, LinkSettings& out, std::string& label) {
    if (n.IsScalar()) {
      const auto& profiles = builtin_link_profiles();
      const auto it = profiles.find(n.Scalar());
      if (it == profiles.end()) {
        std::string list;
        for (const auto& [k, v] : profiles) list += (list.empty() ? "" : ", ") + k;
        return fail(n, "unknown link profile '" + n.Scalar() + "' (known: " + list + ")");
      }
      out = it->second;
      label = it->first;
      return true;
    }
    if (!check_keys(n,
                    {"name", "profile", "delay_ms", "jitter_ms", "loss", "burst", "direction",
                     "outages", "timeline", "seed", "side"},
                    "link"))
      return false;
    if (n["profile"]) {
      std::string l;
      if (!link(n["profile"], out, l)) return false;
      label = l;
    }
    if (n["name"] && !text(n["name"], "name", label)) return false;
    if (n["delay_ms"] && !number(n["delay_ms"], "delay_ms", 0.0, 10000.0, out.delay_ms))
      return false;
    if (n["jitter_ms"] && !number(n["jitter_ms"], "jitter_ms", 0.0, 10000.0, out.jitter_ms))
      return false;
    if (n["loss"] && !number(n["loss"], "loss", 0.0, 1.0, out.loss)) return false;
    if (n["burst"] && !number(n["burst"], "burst", 1.0, 1000.0, out.burst)) return false;
    if (n["direction"]) {
      std::string d;
      if (!text(n["direction"], "direction", d)) return false;
      if (d == "both")
        out.direction = LinkDirection::Both;
      else if (d == "tx")
        out.direction = LinkDirection::Tx;
      else if (d == "rx")
        out.direction = LinkDirection::Rx;
      else
        return fail(n["direction"], "'direction' must be tx, rx or both, got '" + d + "'");
    }
    if (n["outages"]) {
      out.outages.clear();
      if (!strings(n["outages"], "outages", out.outages)) return false;
      for (std::size_t i = 0; i < out.outages.size(); ++i) {
        const std::string& o = out.outages[i];
        const auto colon = o.find(':');
        const auto a = parse_double(
            std::string_view(o).substr(0, colon == std::string::npos ? 0 : colon), 0.0);
        const auto b =
            parse_double(colon == std::string::npos ? std::string_view()
                                                    : std::string_view(o).substr(colon + 1));
        if (colon == std::string::npos || !a || !b || !(*b > 0.0))
          return fail(n["outages"][i], "outage '" + o + "' must be START_S:DURATION_S");
      }
    }
    if (n["timeline"] && !existing(n["timeline"], "timeline", out.timeline)) return false;
    if (n["seed"]) {
      double s = 0;
      if (!number(n["seed"], "seed", 0.0, 4294967295.0, s)) return false;
      out.seed = static_cast<std::uint64_t>(s);
    }
    if (n["side"]) {
      std::string s;
      if (!text(n["side"], "side", s)) return false;
      if (s == "watchdog")
        out.side = LinkSide::Watchdog;
      else if (s == "controller")
        out.side = LinkSide::Controller;
      else if (s == "both")
        out.side = LinkSide::Both;
      else
        return fail(n["side"], "'side' must be watchdog, controller or both");
    }
    if (label.empty()) label = "custom";
    return true;
  }

  bool faults(const YAML::Node& n, std::vector<Fault>& out) {
    if (!n.IsSequence()) return fail(n, "'faults' must be a list");
    for (const auto& f : n) {
      if (!check_keys(f, {"at_s", "kind", "target"}, "fault")) return false;
      if (!f["at_s"] || !f["kind"]) return fail(f, "a fault needs 'at_s' and 'kind'");
      Fault fault;
      if (!number(f["at_s"], "at_s", 0.0, 3600.0, fault.at_s)) return false;
      std::string k;
      if (!text(f["kind"], "kind", k)) return false;
      if (k == "kill" || k == "SIGKILL")
        fault.kind = FaultKind::Kill;
      else if (k == "stop" || k == "SIGSTOP")
        fault.kind = FaultKind::Stop;
      else if (k == "cont" || k == "SIGCONT")
        fault.kind = FaultKind::Cont;
      else if (k == "restart")
        fault.kind = FaultKind::Restart;
      else
        return fail(f["kind"], "fault kind must be kill, stop, cont or restart, got '" + k + "'");
      if (f["target"]) {
        std::string t;
        if (!text(f["target"], "target", t)) return false;
        if (t == "watchdog")
          fault.target = FaultTarget::Watchdog;
        else if (t == "controller")
          fault.target = FaultTarget::Controller;
        else
          return fail(f["target"], "fault target must be watchdog or controller, got '" + t + "'");
      }
      // The controller writes the report the verdict needs: it may only be paused and resumed.
      if (fault.target == FaultTarget::Controller && fault.kind != FaultKind::Stop &&
          fault.kind != FaultKind::Cont)
        return fail(f["kind"], std::string("a controller fault must be stop or cont, got '") +
                                   to_string(fault.kind) + "'");
      out.push_back(fault);
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Fault& a, const Fault& b) { return a.at_s < b.at_s; });
    // Every controller stop is resumed before the run ends (a stopped controller never finishes).
    bool stopped = false;
    for (const auto& f : out) {
      if (f.target != FaultTarget::Controller) continue;
      if ((f.kind == FaultKind::Stop) == stopped)
        return fail(n, stopped ? "the controller is stopped twice without a 'cont' in between"
                               : "a controller 'cont' without a 'stop' before it");
      stopped = f.kind == FaultKind::Stop;
    }
    if (stopped)
      return fail(n,
                  "the controller's last 'stop' has no 'cont' after it: the run could never end");
    return true;
  }

  /// `base: FILE`: the keys of another scenario file of the same folder, each replaced by the
  /// same key here (`speed`/`speeds` and `link`/`links` replace each other).
  bool inherit(YAML::Node& root) {
    const YAML::Node b = root["base"];
    std::string name;
    if (!text(b, "base", name)) return false;
    if (name.empty() || name.find('/') != std::string::npos ||
        std::filesystem::path(name).extension() != ".yaml")
      return fail(
          b, "'base' must name a scenario file (*.yaml) in the same folder, got '" + name + "'");
    const auto path = file.parent_path() / name;
    if (path == file) return fail(b, "'base' names this file itself");
    auto text_of = read_text_file(path, kMaxScenarioFileBytes);
    if (!text_of) return fail(b, "'base': " + text_of.error().message);
    if (auto st = config::check_yaml_limits(*text_of, path.string()); !st)
      return fail(b, "'base': " + st.error().message);
    YAML::Node parent;
    try {
      parent = YAML::Load(*text_of);
    } catch (const YAML::Exception& e) {
      return fail(
          b, "'base': " + path.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    if (!parent.IsMap()) return fail(b, "'base': " + path.string() + " is not a scenario mapping");
    if (parent["base"])
      return fail(b, "'base': " + path.string() + " has a 'base' of its own (one level only)");
    // The base must stand on its own: its errors then name its own file and line.
    if (auto own = parse_scenario_text(*text_of, path); !own)
      return fail(b, "'base': " + own.error().message);
    const std::map<std::string, std::string> replaces{
        {"speed", "speeds"}, {"speeds", "speed"}, {"link", "links"}, {"links", "link"}};
    YAML::Node merged(YAML::NodeType::Map);
    for (const auto& kv : parent) {
      const std::string key = kv.first.as<std::string>();
      const auto other = replaces.find(key);
      if (key == "name" || root[key] || (other != replaces.end() && root[other->second])) continue;
      merged[key] = kv.second;
    }
    for (const auto& kv : root)
      if (kv.first.as<std::string>() != "base") merged[kv.first] = kv.second;
    root = merged;
    return true;
  }

  bool load(YAML::Node root, std::vector<Scenario>& out) {
    if (root.IsMap() && root["base"] && !inherit(root)) return false;
    if (!check_keys(root,
                    {"name", "description", "cell", "params", "program", "pendant", "vars", "speed",
                     "speeds", "link", "links", "faults", "initial_joints_deg", "duration_s",
                     "load", "expect", "controller_args", "watchdog_args"},
                    "scenario"))
      return false;
    Scenario base;
    base.file = file;
    base.name = file.stem().string();
    if (root["name"] && !text(root["name"], "name", base.name)) return false;
    for (char c : base.name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'))
        return fail(root["name"] ? root["name"] : root,
                    "name '" + base.name + "' may only hold letters, digits, - and _");
    base.base_name = base.name;
    if (root["description"] && !text(root["description"], "description", base.description))
      return false;
    if (root["cell"]) {
      std::string c;
      if (!text(root["cell"], "cell", c)) return false;
      if (c != "reference" && !existing(root["cell"], "cell", base.cell_dir)) return false;
    }
    if (root["params"] && !existing(root["params"], "params", base.params_file)) return false;
    if (root["program"] && root["pendant"])
      return fail(root["pendant"], "give either 'program' or 'pendant', not both");
    if (root["program"]) {
      base.input = InputKind::Program;
      if (!existing(root["program"], "program", base.input_template)) return false;
    }
    if (root["pendant"]) {
      base.input = InputKind::Pendant;
      if (!existing(root["pendant"], "pendant", base.input_template)) return false;
    }
    if (root["vars"]) {
      if (!root["vars"].IsMap())
        return fail(root["vars"], "'vars' must be a mapping of names to numbers");
      for (const auto& kv : root["vars"]) {
        const std::string k = kv.first.as<std::string>();
        double v = 0.0;
        if (!number(kv.second, k, -1e9, 1e9, v)) return false;
        base.vars[k] = v;
      }
    }
    if (root["speed"] && root["speeds"])
      return fail(root["speeds"], "give either 'speed' or 'speeds', not both");
    if (root["speed"] && !number(root["speed"], "speed", 0.1, 100.0, base.speed_pct)) return false;
    if (root["link"] && root["links"])
      return fail(root["links"], "give either 'link' or 'links', not both");
    if (root["link"] && !link(root["link"], base.link, base.link_label)) return false;
    if (root["faults"] && !faults(root["faults"], base.faults)) return false;
    if (root["initial_joints_deg"]) {
      const YAML::Node j = root["initial_joints_deg"];
      if (!j.IsSequence() || j.size() < 6 || j.size() > 8)
        return fail(j,
                    "'initial_joints_deg' must list 6 to 8 joint values in degrees (J1..J6, then "
                    "the table)");
      for (const auto& e : j) {
        double v = 0.0;
        if (!number(e, "initial_joints_deg", -720.0, 720.0, v)) return false;
        base.initial_joints_deg.push_back(v);
      }
    }
    if (root["duration_s"] &&
        !number(root["duration_s"], "duration_s", 0.5, 120.0, base.duration_s))
      return false;
    if (root["load"]) {
      double l = 0.0;
      if (!number(root["load"], "load", 0.0, kMaxLoadProcesses, l)) return false;
      if (l != std::floor(l))
        return fail(root["load"], "'load' must be a whole number of busy processes");
      base.load = static_cast<int>(l);
    }
    if (!root["expect"]) return fail(root, "missing 'expect' (with at least 'danger: true|false')");
    {
      const YAML::Node e = root["expect"];
      if (!check_keys(e, {"danger", "program_completed", "frozen_alarm"}, "expect")) return false;
      if (!e["danger"]) return fail(e, "'expect' needs 'danger: true|false'");
      if (!boolean(e["danger"], "danger", base.danger)) return false;
      base.expect_program_completed = !base.danger && base.input != InputKind::Pendant;
      if (e["program_completed"] &&
          !boolean(e["program_completed"], "program_completed", base.expect_program_completed))
        return false;
      if (e["frozen_alarm"] &&
          !boolean(e["frozen_alarm"], "frozen_alarm", base.expect_frozen_alarm))
        return false;
    }
    if (root["controller_args"] &&
        !strings(root["controller_args"], "controller_args", base.controller_args))
      return false;
    if (root["watchdog_args"] &&
        !strings(root["watchdog_args"], "watchdog_args", base.watchdog_args))
      return false;

    // Matrix axes.
    std::vector<std::pair<std::string, double>> speeds;
    if (root["speeds"]) {
      const YAML::Node s = root["speeds"];
      if (!s.IsMap() || s.size() == 0)
        return fail(s, "'speeds' must map labels to percentages, e.g. {slow: 10, full: 100}");
      for (const auto& kv : s) {
        double v = 0.0;
        const std::string label = kv.first.as<std::string>();
        if (!number(kv.second, label, 0.1, 100.0, v)) return false;
        speeds.emplace_back(label, v);
      }
    } else {
      speeds.emplace_back("", base.speed_pct);
    }
    std::vector<std::pair<std::string, LinkSettings>> links;
    if (root["links"]) {
      const YAML::Node l = root["links"];
      if (!l.IsSequence() || l.size() == 0)
        return fail(l, "'links' must be a non-empty list of profiles");
      for (const auto& e : l) {
        LinkSettings ls;
        std::string label;
        if (!link(e, ls, label)) return false;
        links.emplace_back(label, ls);
      }
    } else {
      links.emplace_back("", base.link);
    }
    std::set<std::string> names;
    for (const auto& [sl, sv] : speeds) {
      for (const auto& [ll, lv] : links) {
        Scenario s = base;
        s.speed_pct = sv;
        if (!sl.empty()) {
          s.speed_label = sl;
          s.name += "." + sl;
        }
        s.link = lv;
        if (!ll.empty()) {
          s.link_label = ll;
          s.name += "." + ll;
        }
        s.vars["speed_pct"] = s.speed_pct;
        if (!names.insert(s.name).second)
          return fail(root, "matrix gives the name '" + s.name + "' twice");
        out.push_back(std::move(s));
      }
    }
    return true;
  }
};

}  // namespace

Result<std::vector<Scenario>, ScenarioErr> load_scenario_file(const std::filesystem::path& file) {
  auto text = read_text_file(file, kMaxScenarioFileBytes);
  if (!text) return Err{ScenarioError::FileNotFound, "scenario file " + text.error().message};
  return parse_scenario_text(*text, file);
}

Result<std::vector<Scenario>, ScenarioErr> parse_scenario_text(const std::string& text,
                                                               const std::filesystem::path& file) {
  if (auto st = config::check_yaml_limits(text, file.string()); !st) {
    return Err{st.error().code == config::ConfigError::Syntax ? ScenarioError::Parse
                                                              : ScenarioError::Field,
               st.error().message};
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return Err{ScenarioError::Parse,
               file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg};
  }
  Reader r{std::filesystem::absolute(file).lexically_normal(), {}};
  std::vector<Scenario> out;
  bool ok = false;
  try {
    ok = r.load(root, out);
  } catch (const YAML::Exception& e) {
    return Err{ScenarioError::Field,
               file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg};
  }
  if (!ok) return Err{ScenarioError::Field, r.error};
  return out;
}

Result<std::vector<Scenario>, ScenarioErr> load_battery(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return Err{ScenarioError::FileNotFound, dir.string() + ": no such scenario folder"};
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Scenario> all;
  std::set<std::string> names;
  for (const auto& f : files) {
    auto r = load_scenario_file(f);
    if (!r) return r.error();
    for (auto& s : *r) {
      if (!names.insert(s.name).second)
        return Err{ScenarioError::Field,
                   f.string() + ": scenario name '" + s.name + "' is used by another file"};
      all.push_back(std::move(s));
    }
  }
  if (all.empty()) return Err{ScenarioError::NotFound, dir.string() + ": no *.yaml scenario files"};
  return all;
}

Result<std::vector<Scenario>, ScenarioErr> resolve(const std::string& name_or_file,
                                                   const std::filesystem::path& dir) {
  std::error_code ec;
  const std::filesystem::path p(name_or_file);
  if (std::filesystem::is_regular_file(p, ec)) return load_scenario_file(p);
  if (std::filesystem::is_regular_file(dir / (name_or_file + ".yaml"), ec))
    return load_scenario_file(dir / (name_or_file + ".yaml"));
  auto all = load_battery(dir);
  if (!all) return all.error();
  std::vector<Scenario> hits;
  for (auto& s : *all)
    if (s.name == name_or_file || s.base_name == name_or_file || glob_match(name_or_file, s.name))
      hits.push_back(s);
  if (hits.empty())
    return Err{ScenarioError::NotFound, "'" + name_or_file +
                                            "' is neither a file nor a scenario of " +
                                            dir.string() + " (./vigil-scenario list shows them)"};
  return hits;
}

bool glob_match(const std::string& pattern, const std::string& text) noexcept {
  std::size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

std::filesystem::path default_battery_dir() {
  if (const char* env = std::getenv("VIGIL_SCENARIO_DIR"); env != nullptr && *env != '\0')
    return env;
  return cell::reference_cell_dir() / "scenarios";
}

}  // namespace vigil::scenario
