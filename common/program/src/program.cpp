// V+-like program parser: SPEED, ACCEL, MOVE/MOVES to #PPOINT/TRANS targets, DELAY.
#include "vigil/program/program.hpp"

#include <cmath>
#include <sstream>

#include "vigil/program/line_text.hpp"

namespace vigil::program {

const char* to_string(ProgramError e) noexcept {
  switch (e) {
    case ProgramError::FileNotFound:
      return "file not found";
    case ProgramError::Syntax:
      return "syntax error";
    case ProgramError::OutOfRange:
      return "value out of range";
    case ProgramError::Unreachable:
      return "target unreachable";
    case ProgramError::Structure:
      return "program structure";
  }
  return "unknown program error";
}

Iso3 trans_to_pose(Scalar x_mm, Scalar y_mm, Scalar z_mm, Scalar yaw_deg, Scalar pitch_deg,
                   Scalar roll_deg) noexcept {
  Iso3 T = Iso3::Identity();
  T.linear() = (Eigen::AngleAxis<Scalar>(deg2rad(yaw_deg), Vec3::UnitZ()) *
                Eigen::AngleAxis<Scalar>(deg2rad(pitch_deg), Vec3::UnitY()) *
                Eigen::AngleAxis<Scalar>(deg2rad(roll_deg), Vec3::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Vec3(x_mm, y_mm, z_mm) * 1e-3;
  return T;
}

namespace {

using Err = Error<ProgramError>;

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

struct Parser {
  const std::string& origin;
  const ProgramContext& ctx;
  Program prog;
  double speed_always = 100.0;
  double speed_once = -1.0;  ///< SPEED without ALWAYS: next motion only
  double accel = 100.0, decel = 100.0;
  double table_rad = 0.0;
  bool in_program = false, seen_program = false, ended = false;

  Err err(std::size_t line, ProgramError code, const std::string& why) const {
    return Err{code, origin + ":" + std::to_string(line) + ": " + why};
  }

  /// "NAME(a, b, c)" with NAME already matched: the numbers inside the parentheses.
  std::optional<Err> args(std::size_t line, std::string_view rest, const char* what,
                          std::vector<double>& out) const {
    rest = text::trim(rest);
    if (rest.empty() || rest.front() != '(' || rest.back() != ')') {
      return err(line, ProgramError::Syntax, std::string(what) + " needs (v1, v2, ...)");
    }
    std::string_view inner = rest.substr(1, rest.size() - 2);
    out.clear();
    std::size_t i = 0;
    while (true) {
      std::size_t j = inner.find(',', i);
      std::string_view tok =
          inner.substr(i, j == std::string_view::npos ? std::string_view::npos : j - i);
      auto v = text::number(tok);
      if (!v) {
        return err(line, ProgramError::Syntax,
                   std::string(what) + ": '" + std::string(text::trim(tok)) + "' is not a number");
      }
      out.push_back(*v);
      if (j == std::string_view::npos) break;
      i = j + 1;
    }
    return std::nullopt;
  }

  std::optional<Err> check_joint(std::size_t line, std::size_t j, double rad) const {
    if (rad < ctx.q_min_rad[j] - 1e-12 || rad > ctx.q_max_rad[j] + 1e-12) {
      const bool table = static_cast<int>(j) == ctx.table_q_index;
      return err(line, ProgramError::OutOfRange,
                 (table ? std::string("table") : "J" + std::to_string(j + 1)) + " = " +
                     fmt(rad2deg(rad)) + " deg is outside [" + fmt(rad2deg(ctx.q_min_rad[j])) +
                     ", " + fmt(rad2deg(ctx.q_max_rad[j])) + "] deg");
    }
    return std::nullopt;
  }

  void apply_speed(firmware::MoveSpec& m) {
    m.speed_pct = speed_once > 0 ? speed_once : speed_always;
    speed_once = -1.0;
    m.accel_pct = accel;
    m.decel_pct = decel;
  }

  /// #PPOINT(j1, ..., j6[, table]) in degrees: a joint target.
  std::optional<Err> ppoint_target(std::size_t line, std::string_view args_text,
                                   firmware::MoveSpec& m) {
    std::vector<double> v;
    const std::size_t arm = ctx.dof > 6 ? 6 : ctx.dof;
    const bool has_table = ctx.table_q_index >= 0;
    if (auto e = args(line, args_text, "#PPOINT", v)) return e;
    if (v.size() != arm && !(has_table && v.size() == arm + 1)) {
      return err(line, ProgramError::Syntax,
                 "#PPOINT takes " + std::to_string(arm) + " joint angles" +
                     (has_table ? " (plus an optional table angle)" : "") + ", got " +
                     std::to_string(v.size()));
    }
    m.q_target_rad = ctx.initial_q_rad;
    for (std::size_t j = 0; j < arm; ++j) {
      m.q_target_rad[j] = deg2rad(v[j]);
      if (auto e = check_joint(line, j, m.q_target_rad[j])) return e;
    }
    if (has_table) {
      const auto t = static_cast<std::size_t>(ctx.table_q_index);
      if (v.size() == arm + 1) {
        if (auto e = check_joint(line, t, deg2rad(v[arm]))) return e;
        table_rad = deg2rad(v[arm]);
      }
      m.q_target_rad[t] = table_rad;
      m.table_target_rad = table_rad;
    }
    return std::nullopt;
  }

  /// TRANS(x, y, z, yaw, pitch, roll[, table]) in mm and degrees: a Cartesian target, checked
  /// reachable by the arm's IK when the context has an arm.
  std::optional<Err> trans_target(std::size_t line, std::string_view args_text,
                                  firmware::MoveSpec& m) {
    std::vector<double> v;
    const bool has_table = ctx.table_q_index >= 0;
    if (auto e = args(line, args_text, "TRANS", v)) return e;
    if (v.size() != 6 && !(has_table && v.size() == 7)) {
      return err(line, ProgramError::Syntax,
                 "TRANS takes x, y, z (mm), yaw, pitch, roll (deg)" +
                     std::string(has_table ? " and an optional table angle (deg)" : "") + ", got " +
                     std::to_string(v.size()) + " values");
    }
    if (has_table && v.size() == 7) {
      const auto t = static_cast<std::size_t>(ctx.table_q_index);
      if (auto e = check_joint(line, t, deg2rad(v[6]))) return e;
      table_rad = deg2rad(v[6]);
    }
    const Iso3 T_base_tool = trans_to_pose(v[0], v[1], v[2], v[3], v[4], v[5]);
    const Iso3 T_world_tool = ctx.arm ? Iso3(ctx.arm->T_world_base * T_base_tool) : T_base_tool;
    if (ctx.arm) {
      const auto sol = ctx.arm->solve(T_world_tool);
      if (sol.status == kinematics::IkStatus::Unreachable || sol.q.empty()) {
        return err(line, ProgramError::Unreachable,
                   "TRANS(" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + ", ...) is " +
                       (sol.status == kinematics::IkStatus::OutOfLimits
                            ? "reachable only outside the joint limits"
                            : "outside the arm's workspace"));
      }
    }
    m.cartesian_target = true;
    const Quat q(T_world_tool.linear());
    m.p_target_m = {T_world_tool.translation().x(), T_world_tool.translation().y(),
                    T_world_tool.translation().z()};
    m.quat_target_wxyz = {q.w(), q.x(), q.y(), q.z()};
    m.q_target_rad = ctx.initial_q_rad;
    if (has_table) {
      m.table_target_rad = table_rad;
      m.q_target_rad[static_cast<std::size_t>(ctx.table_q_index)] = table_rad;
    }
    return std::nullopt;
  }

  std::optional<Err> motion(std::size_t line, bool straight, std::string_view rest) {
    rest = text::trim(rest);
    const std::string up = text::upper(rest);
    firmware::MoveSpec m;
    m.id = static_cast<std::uint32_t>(line);
    m.type = straight ? firmware::MoveType::Linear : firmware::MoveType::Joint;
    if (up.rfind("#PPOINT", 0) == 0) {
      if (straight) {
        return err(line, ProgramError::Structure,
                   "MOVES needs a Cartesian target: use MOVES TRANS(...), or MOVE #PPOINT(...)");
      }
      if (auto e = ppoint_target(line, rest.substr(7), m)) return e;
    } else if (up.rfind("TRANS", 0) == 0) {
      if (auto e = trans_target(line, rest.substr(5), m)) return e;
    } else {
      return err(line, ProgramError::Syntax,
                 std::string(straight ? "MOVES" : "MOVE") +
                     " needs a target: #PPOINT(j1, ..., j6) or TRANS(x, y, z, yaw, pitch, roll)");
    }
    apply_speed(m);
    return push(line, m);
  }

  std::optional<Err> push(std::size_t line, const firmware::MoveSpec& m) {
    if (prog.moves.size() >= ctx.max_instructions) {
      return err(line, ProgramError::Structure,
                 "more than " + std::to_string(ctx.max_instructions) + " motion instructions");
    }
    prog.moves.push_back(m);
    return std::nullopt;
  }

  std::optional<Err> program_header(std::size_t n, std::string_view rest) {
    if (seen_program || !prog.moves.empty()) {
      return err(n, ProgramError::Structure, ".PROGRAM must be the first line, once");
    }
    seen_program = in_program = true;
    const auto paren = rest.find('(');
    prog.name = std::string(text::trim(rest.substr(0, paren)));
    if (prog.name.empty()) return err(n, ProgramError::Syntax, ".PROGRAM needs a name");
    return std::nullopt;
  }

  std::optional<Err> program_end(std::size_t n, std::string_view rest) {
    if (!in_program) return err(n, ProgramError::Structure, ".END without .PROGRAM");
    if (!rest.empty()) return err(n, ProgramError::Syntax, ".END takes no argument");
    ended = true;
    return std::nullopt;
  }

  /// SPEED pct [ALWAYS]
  std::optional<Err> speed(std::size_t n, const std::vector<std::string>& w) {
    if (w.size() < 2 || w.size() > 3) {
      return err(n, ProgramError::Syntax, "SPEED takes a percentage and an optional ALWAYS");
    }
    const auto v = text::number(w[1]);
    if (!v) return err(n, ProgramError::Syntax, "SPEED: '" + w[1] + "' is not a number");
    if (*v <= 0.0 || *v > 100.0) {
      return err(n, ProgramError::OutOfRange, "SPEED " + fmt(*v) + " is outside (0, 100] %");
    }
    if (w.size() == 3) {
      if (text::upper(w[2]) != "ALWAYS") {
        return err(n, ProgramError::Syntax, "SPEED: expected ALWAYS, got '" + w[2] + "'");
      }
      speed_always = *v;
      speed_once = -1.0;
    } else {
      speed_once = *v;
    }
    return std::nullopt;
  }

  /// ACCEL a [d]: V+ writes "ACCEL a, d"; commas and blanks are both accepted.
  std::optional<Err> accel_decel(std::size_t n, std::string_view rest) {
    std::string r(rest);
    for (auto& c : r) {
      if (c == ',') c = ' ';
    }
    const auto a = text::words(r);
    if (a.empty() || a.size() > 2) {
      return err(n, ProgramError::Syntax,
                 "ACCEL takes an acceleration and an optional deceleration (%)");
    }
    double vals[2] = {accel, decel};
    for (std::size_t i = 0; i < a.size(); ++i) {
      const auto v = text::number(a[i]);
      if (!v) return err(n, ProgramError::Syntax, "ACCEL: '" + a[i] + "' is not a number");
      if (*v <= 0.0 || *v > 100.0) {
        return err(n, ProgramError::OutOfRange, "ACCEL " + fmt(*v) + " is outside (0, 100] %");
      }
      vals[i] = *v;
    }
    accel = vals[0];
    if (a.size() == 2) decel = vals[1];
    return std::nullopt;
  }

  /// DELAY seconds
  std::optional<Err> delay(std::size_t n, const std::vector<std::string>& w) {
    if (w.size() != 2) return err(n, ProgramError::Syntax, "DELAY takes one value in seconds");
    const auto v = text::number(w[1]);
    if (!v) return err(n, ProgramError::Syntax, "DELAY: '" + w[1] + "' is not a number");
    if (*v <= 0.0 || *v > 3600.0) {
      return err(n, ProgramError::OutOfRange, "DELAY " + fmt(*v) + " is outside (0, 3600] s");
    }
    firmware::MoveSpec m;
    m.type = firmware::MoveType::Delay;
    m.delay_s = *v;
    m.id = static_cast<std::uint32_t>(n);
    m.speed_pct = speed_always;
    m.accel_pct = accel;
    m.decel_pct = decel;
    return push(n, m);
  }

  std::optional<Err> line(std::size_t n, std::string_view raw) {
    std::string_view l = text::trim(text::strip_comment(raw, ';'));
    if (l.empty()) return std::nullopt;
    if (ended) return err(n, ProgramError::Structure, "text after .END");
    const auto w = text::words(l);
    const std::string kw = text::upper(w[0]);
    std::string_view rest = text::trim(l.substr(w[0].size()));
    if (kw == ".PROGRAM") return program_header(n, rest);
    if (kw == ".END") return program_end(n, rest);
    if (kw == "SPEED") return speed(n, w);
    if (kw == "ACCEL") return accel_decel(n, rest);
    if (kw == "DELAY") return delay(n, w);
    if (kw == "MOVE") return motion(n, false, rest);
    if (kw == "MOVES") return motion(n, true, rest);
    // Let "MOVE#PPOINT(...)" without a blank through as well.
    if (kw.rfind("MOVES", 0) == 0) return motion(n, true, l.substr(5));
    if (kw.rfind("MOVE", 0) == 0) return motion(n, false, l.substr(4));
    return err(n, ProgramError::Syntax, "unknown instruction '" + w[0] + "'");
  }
};

}  // namespace

Result<Program, Error<ProgramError>> parse_program_text(const std::string& text,
                                                        const std::string& origin,
                                                        const ProgramContext& ctx) {
  Parser p{origin, ctx, {}};
  if (ctx.table_q_index >= 0)
    p.table_rad = ctx.initial_q_rad[static_cast<std::size_t>(ctx.table_q_index)];
  const auto ls = text::lines(text);
  for (std::size_t i = 0; i < ls.size(); ++i) {
    if (auto e = p.line(i + 1, ls[i])) return *e;
  }
  if (p.in_program && !p.ended) {
    return Err{ProgramError::Structure,
               origin + ":" + std::to_string(ls.size()) + ": .PROGRAM without .END"};
  }
  if (p.prog.moves.empty()) {
    return Err{ProgramError::Structure,
               origin + ":" + std::to_string(ls.size()) + ": no motion instruction"};
  }
  return std::move(p.prog);
}

Result<Program, Error<ProgramError>> parse_program(const std::filesystem::path& file,
                                                   const ProgramContext& ctx) {
  auto t = text::read_file(file.string(), kMaxProgramFileBytes);
  if (!t) return Err{ProgramError::FileNotFound, "program file " + t.error().message};
  auto r = parse_program_text(*t, file.string(), ctx);
  if (r.ok() && r->name.empty()) {
    auto prog = std::move(r).value();
    prog.name = file.stem().string();
    return prog;
  }
  return r;
}

}  // namespace vigil::program
