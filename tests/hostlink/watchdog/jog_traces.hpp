// Jog traces for the identifier: kinematic generator (every jog mode, firmware-like vibration
// noise) and the evaluation loop shared by test_jog_identifier and jog_eval.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "vigil/kinematics/arm.hpp"
#include "vigil/watchdog/jog_identifier.hpp"

namespace vigil::watchdog::testing {

inline constexpr Scalar kTableSpeed = 1.5;  ///< rad/s at 100 % (generator only)

/// Jog caps as the firmware applies them (25 % of qd_max, 0.25 m/s, 0.5 rad/s).
inline JogLimits jog_limits(const kinematics::ArmKinematics& arm) {
  JogLimits l;
  for (std::size_t j = 0; j < 6; ++j) l.joint_speed_rad_s[j] = 0.25 * arm.qd_max[j];
  l.joint_speed_rad_s[6] = 0.25 * kTableSpeed;
  return l;
}

enum class TraceMode { Joint, WorldTranslate, WorldRotate, ToolTranslate, ToolRotate };
inline const char* to_string(TraceMode m) {
  switch (m) {
    case TraceMode::Joint:
      return "joint";
    case TraceMode::WorldTranslate:
      return "world translate";
    case TraceMode::WorldRotate:
      return "world rotate";
    case TraceMode::ToolTranslate:
      return "tool translate";
    case TraceMode::ToolRotate:
      return "tool rotate";
  }
  return "?";
}
inline bool cartesian(TraceMode m) { return m != TraceMode::Joint; }

/// One recorded trace: samples every 32 ms plus the noise-free truth (for the horizon error).
struct Trace {
  TraceMode mode = TraceMode::Joint;
  int axis = 0;
  std::vector<JogSample> measured;
  std::vector<JointArray> truth_q;  ///< noise-free joints at each sample
  std::vector<Vec3> truth_p;        ///< noise-free tool position at each sample
  std::vector<Quat> truth_R;        ///< noise-free tool orientation at each sample
};

struct TraceOptions {
  Scalar noise_rad = 2e-4;  ///< vibration amplitude (firmware NoiseConfig::amplitude_rad)
  Scalar noise_hz = 12.0;
  Scalar speed_frac = 0.6;  ///< pendant speed fraction
  Scalar duration_s = 2.0;
  std::int64_t period_ns = 32'000'000;
  std::uint64_t seed = 1;
};

/// Generates a jog like the firmware does: speed ramps at 50 % of the limits to the jog speed
/// (joint: 25 % of qd_max; Cartesian 0.25 m/s, rotation 0.5 rad/s), 16 ms profile steps.
inline Trace make_trace(const kinematics::ArmKinematics& arm, const JointArray& q0, TraceMode mode,
                        int axis, int dir, const TraceOptions& o) {
  Trace tr;
  tr.mode = mode;
  tr.axis = axis;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<Scalar> uni(-1.0, 1.0);
  std::array<Scalar, 8> phase{};
  for (auto& p : phase) p = kPi * (uni(rng) + 1.0);
  const Scalar dt = 0.016;
  Scalar v_nom = 0.0, acc = 0.0;
  Vec3 e = Vec3::Unit(axis % 3) * static_cast<Scalar>(dir);
  const Iso3 T0 = arm.tool_pose(ArmJoints{q0[0], q0[1], q0[2], q0[3], q0[4], q0[5]});
  if (mode == TraceMode::ToolTranslate || mode == TraceMode::ToolRotate) e = T0.rotation() * e;
  const bool rot = mode == TraceMode::WorldRotate || mode == TraceMode::ToolRotate;
  if (mode == TraceMode::Joint) {
    const Scalar qd = axis < 6 ? arm.qd_max[static_cast<std::size_t>(axis)] : kTableSpeed;
    v_nom = o.speed_frac * 0.25 * qd;
    acc = 0.5 * 4.0 * qd;
  } else if (rot) {
    v_nom = o.speed_frac * 0.5;
    acc = 6.0;
  } else {
    v_nom = o.speed_frac * 0.25;
    acc = 2.0;
  }
  JointArray q = q0;
  Scalar u = 0.0, ud = 0.0;
  const int cycles = static_cast<int>(o.duration_s / dt);
  const int every = static_cast<int>(o.period_ns / 16'000'000);
  for (int c = 0; c <= cycles; ++c) {
    if (c > 0) {
      ud = std::min(v_nom, ud + acc * dt);
      u += ud * dt;
      if (mode == TraceMode::Joint) {
        q = q0;
        q[static_cast<std::size_t>(axis)] += static_cast<Scalar>(dir) * u;
      } else {
        Iso3 T = T0;
        if (rot) {
          T.linear() = Eigen::AngleAxis<Scalar>(u, e).toRotationMatrix() * T0.rotation();
        } else {
          T.translation() = T0.translation() + e * u;
        }
        ArmJoints seed{q[0], q[1], q[2], q[3], q[4], q[5]}, out{};
        if (!arm.solve_nearest(T, seed, out)) break;  // left the workspace: trace ends
        for (std::size_t j = 0; j < 6; ++j) q[j] = out[j];
      }
    }
    if (c % every != 0) continue;
    const std::int64_t t_ns = static_cast<std::int64_t>(c) * 16'000'000;
    const Scalar t = static_cast<Scalar>(t_ns) * 1e-9;
    JogSample s;
    s.time_ns = t_ns;
    s.q_rad = q;
    for (std::size_t j = 0; j < 7; ++j) {
      s.q_rad[j] += o.noise_rad * std::sin(2.0 * kPi * o.noise_hz * t + phase[j]) +
                    0.25 * o.noise_rad * uni(rng);
    }
    const Iso3 Tm = arm.tool_pose(
        ArmJoints{s.q_rad[0], s.q_rad[1], s.q_rad[2], s.q_rad[3], s.q_rad[4], s.q_rad[5]});
    s.tool_p_m = Tm.translation();
    s.tool_R = Quat(Tm.rotation());
    tr.measured.push_back(s);
    tr.truth_q.push_back(q);
    const Iso3 Tt = arm.tool_pose(ArmJoints{q[0], q[1], q[2], q[3], q[4], q[5]});
    tr.truth_p.push_back(Tt.translation());
    tr.truth_R.push_back(Quat(Tt.rotation()));
  }
  return tr;
}

/// Identification figures over a set of traces.
struct EvalRow {
  std::string label;
  std::size_t decisions = 0;    ///< moving samples where the identifier chose a model
  std::size_t correct = 0;      ///< chosen model == the jog's true model
  std::size_t standstill = 0;   ///< moving samples declared standstill
  std::vector<Scalar> err_mm;   ///< TCP position error at the horizon
  std::vector<Scalar> err_deg;  ///< tool orientation error at the horizon
};

inline Scalar percentile(std::vector<Scalar> v, Scalar q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i =
      static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<Scalar>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

/// Predicted tool pose after h seconds from an estimate.
inline Iso3 predict_tool(const kinematics::ArmKinematics& arm, const JogEstimate& e, Scalar h,
                         const JogLimits& lim) {
  const Scalar ds = e.model == JogModel::Joint || e.model == JogModel::Cartesian
                        ? jog_travel(e.speed_m_s, e.accel_m_s2, jog_speed_cap(e, lim), h)
                        : 0.0;
  if (e.model == JogModel::Cartesian) return jog_tool_at(e, ds);
  const JointArray q = jog_joints_at(e, ds);
  return arm.tool_pose(ArmJoints{q[0], q[1], q[2], q[3], q[4], q[5]});
}

/// Runs the identifier over a trace: from the first full window on, every sample whose true
/// motion has started is a decision; the horizon error compares with the truth h later.
inline void evaluate(const kinematics::ArmKinematics& arm, const Trace& tr, const JogFitConfig& cfg,
                     Scalar horizon_s, EvalRow& row, const JogLimits* limits = nullptr) {
  const JogLimits lim = limits ? *limits : jog_limits(arm);
  JogIdentifier id(cfg);
  const auto steps_ahead = static_cast<std::size_t>(std::lround(horizon_s / 0.032));
  for (std::size_t k = 0; k < tr.measured.size(); ++k) {
    id.push(tr.measured[k]);
    if (id.size() < cfg.window) continue;
    const JointArray& qk = tr.measured[k].q_rad;
    const JogEstimate e =
        id.identify(arm.jacobian(ArmJoints{qk[0], qk[1], qk[2], qk[3], qk[4], qk[5]}));
    ++row.decisions;
    if (e.model == JogModel::Standstill) ++row.standstill;
    const bool want_cart = cartesian(tr.mode);
    if ((want_cart && e.model == JogModel::Cartesian) || (!want_cart && e.model == JogModel::Joint))
      ++row.correct;
    if (k + steps_ahead < tr.measured.size()) {
      const Iso3 T = predict_tool(arm, e, static_cast<Scalar>(steps_ahead) * 0.032, lim);
      row.err_mm.push_back((T.translation() - tr.truth_p[k + steps_ahead]).norm() * 1e3);
      row.err_deg.push_back(
          rad2deg(Quat(T.rotation()).angularDistance(tr.truth_R[k + steps_ahead])));
    }
  }
}

}  // namespace vigil::watchdog::testing
