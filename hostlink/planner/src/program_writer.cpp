#include "vigil/planner/program_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace vigil::planner {
namespace {

std::string fmt(Scalar v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0.0000" || s == "-0.000" || s == "-0.00" || s == "-0.0") s.erase(0, 1);
  return s;
}

}  // namespace

Scalar speed_for_step(const JointArray& a, const JointArray& b,
                      const ProgramOptions& options) noexcept {
  // Path parameter s in [0, 1]: speed and acceleration limits at SPEED/ACCEL 100.
  Scalar v_s = std::numeric_limits<Scalar>::infinity();
  Scalar a_s = std::numeric_limits<Scalar>::infinity();
  bool accel_known = true;
  const std::size_t n = options.arm_joints + (options.table_index >= 0 ? 1 : 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j =
        k < options.arm_joints ? k : static_cast<std::size_t>(options.table_index);
    if (j >= kMaxJoints) continue;
    const Scalar d = std::abs(b[j] - a[j]);
    if (!(d > 0.0)) continue;
    if (options.qd_max_rad_s[j] > 0.0) v_s = std::min(v_s, options.qd_max_rad_s[j] / d);
    if (options.qdd_max_rad_s2[j] > 0.0) {
      a_s = std::min(a_s, options.qdd_max_rad_s2[j] * options.accel_pct / 100.0 / d);
    } else {
      accel_known = false;
    }
  }
  if (!std::isfinite(v_s)) return options.min_speed_pct;
  const Scalar T = options.dt_s;
  Scalar v = 1.0 / T;  // cruise over the whole step
  if (accel_known && std::isfinite(a_s)) {
    const Scalar disc = a_s * a_s * T * T - 4.0 * a_s;
    v = disc >= 0.0 ? 0.5 * (a_s * T - std::sqrt(disc)) : v_s;
  }
  return std::clamp(100.0 * v / v_s, options.min_speed_pct, 100.0);
}

std::string make_program(const std::vector<JointArray>& approach,
                         const std::vector<JointArray>& scan,
                         const std::vector<JointArray>& retreat, const ProgramOptions& options) {
  std::ostringstream os;
  os << ".PROGRAM " << options.name << "()\n";
  for (const std::string& c : options.comments) os << "; " << c << "\n";
  auto move = [&](const JointArray& q) {
    os << "MOVE #PPOINT(";
    for (std::size_t j = 0; j < options.arm_joints; ++j) {
      os << (j ? ", " : "") << fmt(rad2deg(q[j]), 4);
    }
    if (options.table_index >= 0) {
      os << ", " << fmt(rad2deg(q[static_cast<std::size_t>(options.table_index)]), 4);
    }
    os << ")\n";
  };
  if (!approach.empty()) {
    os << "; approach\n";
    for (const JointArray& q : approach) {
      os << "SPEED " << fmt(options.transit_speed_pct, 1) << "\n";
      move(q);
    }
  }
  os << "; scan: " << scan.size() << " steps of " << fmt(options.dt_s, 3) << " s\n";
  os << "ACCEL " << fmt(options.accel_pct, 1) << ", " << fmt(options.accel_pct, 1) << "\n";
  for (std::size_t t = 0; t < scan.size(); ++t) {
    if (t == 0) {
      if (approach.empty()) {
        os << "SPEED " << fmt(options.transit_speed_pct, 1) << "\n";
        move(scan[0]);
      }
      continue;
    }
    os << "SPEED " << fmt(speed_for_step(scan[t - 1], scan[t], options), 1) << "\n";
    move(scan[t]);
  }
  if (!retreat.empty()) {
    os << "; retreat\n";
    for (const JointArray& q : retreat) {
      os << "SPEED " << fmt(options.transit_speed_pct, 1) << "\n";
      move(q);
    }
  }
  os << ".END\n";
  return os.str();
}

}  // namespace vigil::planner
