// Pendant script parser and per-cycle sampler.
#include "vigil/sim/pendant.hpp"

#include <cmath>
#include <sstream>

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

}  // namespace

Result<PendantScript, Error<PendantError>> parse_pendant_text(const std::string& text,
                                                              const std::string& origin,
                                                              std::size_t dof) {
  PendantScript s;
  double last_t = 0.0;
  const auto ls = text::lines(text);
  for (std::size_t i = 0; i < ls.size(); ++i) {
    const std::size_t n = i + 1;
    auto err = [&](PendantError c, const std::string& why) {
      return Err{c, origin + ":" + std::to_string(n) + ": " + why};
    };
    std::string_view l = text::trim(text::strip_comment(text::strip_comment(ls[i], '#'), ';'));
    if (l.empty()) continue;
    auto w = text::words(l);
    std::size_t k = 0;
    double t = last_t;
    if (auto v = text::number(w[0])) {
      t = *v;
      if (t < 0.0 || t > 1e6)
        return err(PendantError::OutOfRange, "time " + fmt(t) + " s is outside [0, 1e6]");
      if (t < last_t) {
        return err(
            PendantError::TimeOrder,
            "time " + fmt(t) + " s is earlier than the previous line's " + fmt(last_t) + " s");
      }
      k = 1;
      if (w.size() == 1) return err(PendantError::Syntax, "a time needs a command after it");
    } else if (std::isdigit(static_cast<unsigned char>(w[0][0])) || w[0][0] == '-' ||
               w[0][0] == '.') {
      return err(PendantError::Syntax, "'" + w[0] + "' is not a valid time");
    }
    last_t = t;
    PendantEvent e;
    e.time_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    e.line = static_cast<std::uint32_t>(n);
    const std::string cmd = text::upper(w[k]);
    const std::size_t nargs = w.size() - k - 1;
    auto want = [&](std::size_t count) -> std::optional<Err> {
      if (nargs != count) {
        return err(PendantError::Syntax, cmd + " takes " + std::to_string(count) + " argument" +
                                             (count == 1 ? "" : "s") + ", got " +
                                             std::to_string(nargs));
      }
      return std::nullopt;
    };
    auto speed = [&](const std::string& word, double& out) -> std::optional<Err> {
      const auto v = text::number(word);
      if (!v) return err(PendantError::Syntax, "speed '" + word + "' is not a number");
      if (*v < 0.0 || *v > 100.0) {
        return err(PendantError::OutOfRange, "speed " + fmt(*v) + " is outside [0, 100] %");
      }
      out = *v;
      return std::nullopt;
    };
    if (cmd == "MODE") {
      if (auto x = want(1)) return *x;
      const std::string m = text::upper(w[k + 1]);
      e.action = PendantAction::Mode;
      if (m == "MANUAL") {
        e.mode = firmware::Mode::Manual;
      } else if (m == "AUTO") {
        e.mode = firmware::Mode::Auto;
      } else {
        return err(PendantError::Syntax, "MODE takes MANUAL or AUTO, got '" + w[k + 1] + "'");
      }
    } else if (cmd == "JOG") {
      // JOG JOINT n +|- speed | JOG WORLD|TOOL axis +|- speed
      if (auto x = want(4)) return *x;
      e.action = PendantAction::Jog;
      const std::string frame = text::upper(w[k + 1]);
      const std::string axis = text::upper(w[k + 2]);
      if (frame == "JOINT") {
        e.jog_mode = firmware::JogMode::Joint;
        const auto j = text::number(axis);
        if (!j || *j != std::floor(*j)) {
          return err(PendantError::Syntax,
                     "JOG JOINT takes a joint number, got '" + w[k + 2] + "'");
        }
        if (*j < 1 || *j > static_cast<double>(dof)) {
          return err(PendantError::OutOfRange,
                     "joint " + fmt(*j) + " is outside 1.." + std::to_string(dof));
        }
        e.axis = static_cast<std::uint8_t>(*j - 1);
      } else if (frame == "WORLD" || frame == "TOOL") {
        e.jog_mode = frame == "WORLD" ? firmware::JogMode::World : firmware::JogMode::Tool;
        int found = -1;
        for (int a = 0; a < 6; ++a) {
          if (axis == kAxes[a]) found = a;
        }
        if (found < 0) {
          return err(PendantError::Syntax,
                     "axis '" + w[k + 2] + "' is not one of X, Y, Z, RX, RY, RZ");
        }
        e.axis = static_cast<std::uint8_t>(found);
      } else {
        return err(PendantError::Syntax, "JOG takes JOINT, WORLD or TOOL, got '" + w[k + 1] + "'");
      }
      const std::string& dir = w[k + 3];
      if (dir == "+") {
        e.direction = 1;
      } else if (dir == "-") {
        e.direction = -1;
      } else {
        return err(PendantError::Syntax, "direction must be + or -, got '" + dir + "'");
      }
      if (auto x = speed(w[k + 4], e.speed_pct)) return *x;
    } else if (cmd == "RELEASE") {
      if (auto x = want(0)) return *x;
      e.action = PendantAction::Release;
    } else if (cmd == "SPEED") {
      if (auto x = want(1)) return *x;
      e.action = PendantAction::Speed;
      if (auto x = speed(w[k + 1], e.speed_pct)) return *x;
    } else if (cmd == "ESTOP") {
      if (nargs == 1 && text::upper(w[k + 1]) == "HOLD") {
        e.action = PendantAction::EStopHold;
      } else if (nargs == 0) {
        e.action = PendantAction::EStop;
      } else {
        return err(PendantError::Syntax, "ESTOP takes nothing or HOLD");
      }
    } else if (cmd == "ESTOP_RELEASE") {
      if (auto x = want(0)) return *x;
      e.action = PendantAction::EStopRelease;
    } else if (cmd == "RESET") {
      if (auto x = want(0)) return *x;
      e.action = PendantAction::Reset;
    } else if (cmd == "START") {
      if (auto x = want(0)) return *x;
      e.action = PendantAction::Start;
    } else {
      return err(PendantError::Syntax,
                 "unknown command '" + w[k] +
                     "' (MODE, JOG, RELEASE, SPEED, ESTOP, ESTOP_RELEASE, RESET, START)");
    }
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
