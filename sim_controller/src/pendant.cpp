// Pendant script parser and per-cycle sampler.
#include "vigil/sim/pendant.hpp"

#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "vigil/program/line_text.hpp"

namespace vigil::sim {
namespace text = program::text;

const char* to_string(PendantError e) noexcept {
  switch (e) {
    case PendantError::FileNotFound:
      return "file not found";
    case PendantError::Syntax:
      return "syntax error";
    case PendantError::OutOfRange:
      return "value out of range";
    case PendantError::TimeOrder:
      return "time goes backwards";
  }
  return "unknown pendant error";
}

namespace {

using Err = Error<PendantError>;

constexpr const char* kAxes[6] = {"X", "Y", "Z", "RX", "RY", "RZ"};

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// One script line split into words, with its place for error messages.
struct Line {
  const std::string& origin;
  std::size_t n;               ///< line number, 1-based
  std::vector<std::string> w;  ///< the words
  std::size_t k = 0;           ///< index of the command (1 after a time)
  std::string cmd;             ///< the command, upper case
  std::size_t nargs = 0;       ///< words after the command
  std::size_t dof = 0;

  [[nodiscard]] Err err(PendantError c, const std::string& why) const {
    return Err{c, origin + ":" + std::to_string(n) + ": " + why};
  }
  [[nodiscard]] const std::string& arg(std::size_t i) const { return w[k + 1 + i]; }
  [[nodiscard]] Status<Err> want(std::size_t count) const {
    if (nargs == count) return {};
    return err(PendantError::Syntax, cmd + " takes " + std::to_string(count) + " argument" +
                                         (count == 1 ? "" : "s") + ", got " +
                                         std::to_string(nargs));
  }
  [[nodiscard]] Status<Err> speed(const std::string& word, double& out) const {
    const auto v = text::number(word);
    if (!v) return err(PendantError::Syntax, "speed '" + word + "' is not a number");
    if (*v < 0.0 || *v > 100.0) {
      return err(PendantError::OutOfRange, "speed " + fmt(*v) + " is outside [0, 100] %");
    }
    out = *v;
    return {};
  }
};

/// The optional leading time: sets t (else keeps last_t) and l.k.
Status<Err> parse_time(Line& l, double last_t, double& t) {
  t = last_t;
  const std::string& w0 = l.w[0];
  if (auto v = text::number(w0)) {
    t = *v;
    if (t < 0.0 || t > 1e6)
      return l.err(PendantError::OutOfRange, "time " + fmt(t) + " s is outside [0, 1e6]");
    if (t < last_t) {
      return l.err(
          PendantError::TimeOrder,
          "time " + fmt(t) + " s is earlier than the previous line's " + fmt(last_t) + " s");
    }
    l.k = 1;
    if (l.w.size() == 1) return l.err(PendantError::Syntax, "a time needs a command after it");
  } else if (std::isdigit(static_cast<unsigned char>(w0[0])) || w0[0] == '-' || w0[0] == '.') {
    return l.err(PendantError::Syntax, "'" + w0 + "' is not a valid time");
  }
  return {};
}

Status<Err> parse_mode(const Line& l, PendantEvent& e) {
  if (auto x = l.want(1); !x) return x;
  const std::string m = text::upper(l.arg(0));
  e.action = PendantAction::Mode;
  if (m == "MANUAL") {
    e.mode = firmware::Mode::Manual;
  } else if (m == "AUTO") {
    e.mode = firmware::Mode::Auto;
  } else {
    return l.err(PendantError::Syntax, "MODE takes MANUAL or AUTO, got '" + l.arg(0) + "'");
  }
  return {};
}

/// The frame and axis of a JOG: JOINT n, or WORLD|TOOL X|Y|Z|RX|RY|RZ.
Status<Err> parse_jog_axis(const Line& l, PendantEvent& e) {
  const std::string frame = text::upper(l.arg(0));
  const std::string axis = text::upper(l.arg(1));
  if (frame == "JOINT") {
    e.jog_mode = firmware::JogMode::Joint;
    const auto j = text::number(axis);
    if (!j || *j != std::floor(*j)) {
      return l.err(PendantError::Syntax, "JOG JOINT takes a joint number, got '" + l.arg(1) + "'");
    }
    if (*j < 1 || *j > static_cast<double>(l.dof)) {
      return l.err(PendantError::OutOfRange,
                   "joint " + fmt(*j) + " is outside 1.." + std::to_string(l.dof));
    }
    e.axis = static_cast<std::uint8_t>(*j - 1);
    return {};
  }
  if (frame == "WORLD" || frame == "TOOL") {
    e.jog_mode = frame == "WORLD" ? firmware::JogMode::World : firmware::JogMode::Tool;
    int found = -1;
    for (int a = 0; a < 6; ++a) {
      if (axis == kAxes[a]) found = a;
    }
    if (found < 0) {
      return l.err(PendantError::Syntax,
                   "axis '" + l.arg(1) + "' is not one of X, Y, Z, RX, RY, RZ");
    }
    e.axis = static_cast<std::uint8_t>(found);
    return {};
  }
  return l.err(PendantError::Syntax, "JOG takes JOINT, WORLD or TOOL, got '" + l.arg(0) + "'");
}

/// JOG JOINT n +|- speed | JOG WORLD|TOOL axis +|- speed
Status<Err> parse_jog(const Line& l, PendantEvent& e) {
  if (auto x = l.want(4); !x) return x;
  e.action = PendantAction::Jog;
  if (auto x = parse_jog_axis(l, e); !x) return x;
  const std::string& dir = l.arg(2);
  if (dir == "+") {
    e.direction = 1;
  } else if (dir == "-") {
    e.direction = -1;
  } else {
    return l.err(PendantError::Syntax, "direction must be + or -, got '" + dir + "'");
  }
  return l.speed(l.arg(3), e.speed_pct);
}

/// Commands without a frame: RELEASE, SPEED, ESTOP [HOLD], ESTOP_RELEASE, RESET, START.
Status<Err> parse_button(const Line& l, PendantEvent& e) {
  if (l.cmd == "SPEED") {
    if (auto x = l.want(1); !x) return x;
    e.action = PendantAction::Speed;
    return l.speed(l.arg(0), e.speed_pct);
  }
  if (l.cmd == "ESTOP") {
    if (l.nargs == 1 && text::upper(l.arg(0)) == "HOLD") {
      e.action = PendantAction::EStopHold;
    } else if (l.nargs == 0) {
      e.action = PendantAction::EStop;
    } else {
      return l.err(PendantError::Syntax, "ESTOP takes nothing or HOLD");
    }
    return {};
  }
  static constexpr std::pair<const char*, PendantAction> kNoArgs[] = {
      {"RELEASE", PendantAction::Release},
      {"ESTOP_RELEASE", PendantAction::EStopRelease},
      {"RESET", PendantAction::Reset},
      {"START", PendantAction::Start}};
  for (const auto& [name, action] : kNoArgs) {
    if (l.cmd != name) continue;
    if (auto x = l.want(0); !x) return x;
    e.action = action;
    return {};
  }
  return l.err(PendantError::Syntax,
               "unknown command '" + l.w[l.k] +
                   "' (MODE, JOG, RELEASE, SPEED, ESTOP, ESTOP_RELEASE, RESET, START)");
}

}  // namespace

Result<PendantScript, Error<PendantError>> parse_pendant_text(const std::string& text,
                                                              const std::string& origin,
                                                              std::size_t dof) {
  PendantScript s;
  double last_t = 0.0;
  const auto ls = text::lines(text);
  for (std::size_t i = 0; i < ls.size(); ++i) {
    std::string_view body = text::trim(text::strip_comment(text::strip_comment(ls[i], '#'), ';'));
    if (body.empty()) continue;
    Line l{origin, i + 1, text::words(body), 0, {}, 0, dof};
    double t = 0.0;
    if (auto x = parse_time(l, last_t, t); !x) return x.error();
    last_t = t;
    l.cmd = text::upper(l.w[l.k]);
    l.nargs = l.w.size() - l.k - 1;
    PendantEvent e;
    e.time_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    e.line = static_cast<std::uint32_t>(l.n);
    Status<Err> st = l.cmd == "MODE"  ? parse_mode(l, e)
                     : l.cmd == "JOG" ? parse_jog(l, e)
                                      : parse_button(l, e);
    if (!st) return st.error();
    s.events.push_back(e);
  }
  return s;
}

Result<PendantScript, Error<PendantError>> parse_pendant(const std::filesystem::path& file,
                                                         std::size_t dof) {
  auto t = text::read_file(file.string(), kMaxScriptFileBytes);
  if (!t) return Err{PendantError::FileNotFound, "pendant script " + t.error().message};
  return parse_pendant_text(*t, file.string(), dof);
}

void PendantSampler::sample(std::int64_t now_ns, firmware::PendantInput& out) noexcept {
  bool estop_press = false;
  bool reset_press = false;
  bool start_press = false;
  const auto& ev = script_->events;
  // Bounded: each event is applied once over the whole run.
  while (next_ < ev.size() && ev[next_].time_ns <= now_ns) {
    const PendantEvent& e = ev[next_++];
    switch (e.action) {
      case PendantAction::Mode:
        held_.mode_switch = e.mode;
        break;
      case PendantAction::Jog:
        held_.jog_mode = e.jog_mode;
        held_.jog_axis = e.axis;
        held_.jog_direction = e.direction;
        held_.jog_speed_pct = e.speed_pct;
        break;
      case PendantAction::Release:
        held_.jog_direction = 0;
        break;
      case PendantAction::Speed:
        held_.jog_speed_pct = e.speed_pct;
        break;
      case PendantAction::EStop:
        estop_press = true;
        break;
      case PendantAction::EStopHold:
        estop_held_ = true;
        break;
      case PendantAction::EStopRelease:
        estop_held_ = false;
        break;
      case PendantAction::Reset:
        reset_press = true;
        break;
      case PendantAction::Start:
        start_press = true;
        break;
    }
  }
  out = held_;
  out.estop_pressed = estop_held_ || estop_press;
  out.reset_pressed = reset_press;
  out.start_pressed = start_press;
}

}  // namespace vigil::sim
