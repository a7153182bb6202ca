// Eq. 1 / eq. 2 identification by robust (Huber, IRLS) total least squares.
//
// With a free speed factor per sample, both models say the same thing: the samples lie on a
// straight line of a suitable space (joint space for eq. 1; position x rotation-vector space
// for eq. 2, where R(t) = R_r(theta(t)) R(0) makes log(R(t) R(0)^-1) = theta(t) r a line
// through the origin). Minimising the squared residuals over the line's point, its direction
// (the constant weights) and every per-sample s is a rank-1 total least squares problem, whose
// global minimum is the principal eigenvector of the weighted scatter matrix: the exact
// solution of the nonlinear least squares, with no Gauss-Newton iterations that could stall.
// Vibration outliers are down-weighted by a Huber loss (iteratively reweighted).
#include "vigil/watchdog/jog_identifier.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace vigil::watchdog {

const char* to_string(JogModel m) noexcept {
  switch (m) {
    case JogModel::Unknown:
      return "unknown";
    case JogModel::Standstill:
      return "standstill";
    case JogModel::Joint:
      return "joint";
    case JogModel::Cartesian:
      return "cartesian";
  }
  return "?";
}

namespace {

constexpr int kJ = 7;  // arm + table: the joint-model space
using VecJ = Eigen::Matrix<Scalar, kJ, 1>;
using MatJ = Eigen::Matrix<Scalar, kJ, kJ>;
using Vec6 = Eigen::Matrix<Scalar, 6, 1>;

template <int D>
struct LineFit {
  Eigen::Matrix<Scalar, D, 1> centre = Eigen::Matrix<Scalar, D, 1>::Zero();
  Eigen::Matrix<Scalar, D, 1> dir = Eigen::Matrix<Scalar, D, 1>::Zero();
  std::array<Scalar, kMaxFitWindow> sigma{};
  std::array<Scalar, kMaxFitWindow> weight{};
  Scalar loss = std::numeric_limits<Scalar>::infinity();  // robust RMS, same unit as y
};

Scalar huber_rho(Scalar r, Scalar h) noexcept { return r <= h ? 0.5 * r * r : h * (r - 0.5 * h); }

/// Robust rank-1 fit of y[0..n). extra_sq[k]: squared residual the line cannot explain
/// (e.g. table motion in the Cartesian model), added to the perpendicular one.
template <int D>
void fit_line(const Eigen::Matrix<Scalar, D, 1>* y, const Scalar* extra_sq, std::size_t n,
              Scalar huber, int iterations, LineFit<D>& out) noexcept {
  using V = Eigen::Matrix<Scalar, D, 1>;
  using M = Eigen::Matrix<Scalar, D, D>;
  for (std::size_t k = 0; k < n; ++k) out.weight[k] = 1.0;
  std::array<Scalar, kMaxFitWindow> r{};
  const int passes = std::clamp(iterations, 1, 16);
  for (int it = 0; it < passes; ++it) {
    Scalar wsum = 0.0;
    V c = V::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      c += out.weight[k] * y[k];
      wsum += out.weight[k];
    }
    c /= std::max(wsum, 1e-12);
    M C = M::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      const V d = y[k] - c;
      C.noalias() += out.weight[k] * d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<M> es(C);
    V u = es.eigenvectors().col(D - 1);
    if (!u.allFinite() || u.norm() < 0.5) u = V::UnitX();
    u.normalize();
    out.centre = c;
    out.dir = u;
    for (std::size_t k = 0; k < n; ++k) {
      const V d = y[k] - c;
      const Scalar s = d.dot(u);
      const Scalar perp_sq = std::max((d - s * u).squaredNorm(), 0.0);
      r[k] = std::sqrt(perp_sq + (extra_sq ? extra_sq[k] : 0.0));
      out.sigma[k] = s;
      out.weight[k] = r[k] <= huber ? 1.0 : huber / r[k];
    }
  }
  // Orient the direction along the motion (oldest -> newest).
  if (n >= 2 && out.sigma[n - 1] < out.sigma[0]) {
    out.dir = -out.dir;
    for (std::size_t k = 0; k < n; ++k) out.sigma[k] = -out.sigma[k];
  }
  Scalar rho = 0.0;
  for (std::size_t k = 0; k < n; ++k) rho += huber_rho(r[k], huber);
  out.loss = std::sqrt(2.0 * rho / static_cast<Scalar>(std::max<std::size_t>(n, 1)));
}

/// Weighted quadratic fit sigma(tau) = b0 + b1 tau + b2 tau^2 (tau = 0 at the newest sample).
void fit_speed(const Scalar* tau, const Scalar* sigma, const Scalar* w, std::size_t n,
               Scalar& s_now, Scalar& v, Scalar& a, bool allow_quadratic = true) noexcept {
  const bool quadratic = allow_quadratic && n >= 4;
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d phi(1.0, tau[k], quadratic ? tau[k] * tau[k] : 0.0);
    N.noalias() += w[k] * phi * phi.transpose();
    b += w[k] * sigma[k] * phi;
  }
  if (!quadratic) N(2, 2) = 1.0;
  const Eigen::Vector3d x = N.ldlt().solve(b);
  if (!x.allFinite()) {
    s_now = n ? sigma[n - 1] : 0.0;
    v = a = 0.0;
    return;
  }
  s_now = x(0);
  v = x(1);
  a = 2.0 * x(2);
}

Vec3 log_so3(const Quat& q_in) noexcept {
  Quat q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const Scalar sn = v.norm();
  if (sn < 1e-12) return 2.0 * v;
  const Scalar angle = 2.0 * std::atan2(sn, q.w());
  return v * (angle / sn);
}

Quat exp_so3(const Vec3& w) noexcept {
  const Scalar angle = w.norm();
  if (angle < 1e-12) return Quat::Identity();
  return Quat(Eigen::AngleAxis<Scalar>(angle, w / angle));
}

}  // namespace

Scalar jog_travel(Scalar v, Scalar a, Scalar v_cap, Scalar h) noexcept {
  if (!(h > 0.0) || !std::isfinite(v) || !std::isfinite(a)) return 0.0;
  v = std::max(v, 0.0);
  v_cap = std::max(v_cap, v);
  if (a > 0.0) {
    const Scalar t_cap = (v_cap - v) / a;
    if (h <= t_cap) return v * h + 0.5 * a * h * h;
    return v * t_cap + 0.5 * a * t_cap * t_cap + v_cap * (h - t_cap);
  }
  if (a < 0.0) {
    const Scalar t_stop = std::min(h, v / -a);
    return std::max(0.0, v * t_stop + 0.5 * a * t_stop * t_stop);
  }
  return v * h;
}

Scalar jog_speed_cap(const JogEstimate& e, const JogLimits& lim) noexcept {
  Scalar cap = std::numeric_limits<Scalar>::infinity();
  if (e.model == JogModel::Joint) {
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      const Scalar rate = std::abs(e.dq_dsigma[j]);
      if (lim.joint_speed_rad_s[j] > 0.0 && rate > 1e-9)
        cap = std::min(cap, lim.joint_speed_rad_s[j] / rate);
    }
  } else if (e.model == JogModel::Cartesian) {
    const Scalar lin = e.dp_dsigma.norm();
    if (lin > 1e-3 && lim.tcp_speed_m_s > 0.0) cap = std::min(cap, lim.tcp_speed_m_s / lin);
    if (std::abs(e.dtheta_dsigma) > 1e-3 && lim.angular_speed_rad_s > 0.0)
      cap = std::min(cap, lim.angular_speed_rad_s / std::abs(e.dtheta_dsigma));
  }
  if (!std::isfinite(cap)) cap = std::max(e.speed_m_s, 0.0);
  return std::max(cap * std::max(lim.margin, 1.0), std::max(e.speed_m_s, 0.0));
}

JointArray jog_joints_at(const JogEstimate& e, Scalar sigma) noexcept {
  JointArray q = e.q_now_rad;
  if (e.model == JogModel::Joint) {
    for (std::size_t j = 0; j < kMaxJoints; ++j) q[j] += e.dq_dsigma[j] * sigma;
  }
  return q;
}

Iso3 jog_tool_at(const JogEstimate& e, Scalar sigma) noexcept {
  Iso3 T = Iso3::Identity();
  T.translation() = e.p_now_m + e.dp_dsigma * sigma;
  T.linear() =
      (exp_so3(e.axis * (e.dtheta_dsigma * sigma)) * e.R_now).normalized().toRotationMatrix();
  return T;
}

JogIdentifier::JogIdentifier(const JogFitConfig& config) noexcept : config_(config) {
  config_.window = std::clamp<std::size_t>(config_.window, 3, kMaxFitWindow);
  config_.min_samples = std::clamp<std::size_t>(config_.min_samples, 3, config_.window);
  config_.dof = std::clamp<std::size_t>(config_.dof, 1, static_cast<std::size_t>(kJ));
}

void JogIdentifier::push(const JogSample& sample) noexcept {
  if (count_ > 0) {
    const JogSample& newest = ring_[(head_ + kMaxFitWindow - 1) % kMaxFitWindow];
    if (sample.time_ns <= newest.time_ns) reset();
  }
  ring_[head_] = sample;
  head_ = (head_ + 1) % kMaxFitWindow;
  count_ = std::min(count_ + 1, config_.window);
}

const JogSample& JogIdentifier::at(std::size_t i) const noexcept {
  // i = 0 is the oldest of the count_ samples in the window.
  return ring_[(head_ + kMaxFitWindow - count_ + i) % kMaxFitWindow];
}

JogEstimate JogIdentifier::identify(const Jacobian& J_tool) const noexcept {
  JogEstimate best;
  best.samples = count_;
  if (count_ > 0) {
    const JogSample& newest = at(count_ - 1);
    best.time_ns = newest.time_ns;
    best.q_now_rad = newest.q_rad;
    best.p_now_m = newest.tool_p_m;
    best.R_now = newest.tool_R;
    best.table_rad = newest.q_rad[6];
  }
  if (count_ < config_.min_samples) return best;
  fit(count_, J_tool, best);
  const std::size_t half = count_ / 2;
  if (half >= config_.min_samples) {
    // A key change leaves the old samples on another line: the newer half then fits much better.
    JogEstimate recent;
    fit(half, J_tool, recent);
    const Scalar full = std::min(best.loss_joint_m, best.loss_cart_m);
    const Scalar part = std::min(recent.loss_joint_m, recent.loss_cart_m);
    if (part < config_.change_ratio * full && full > config_.huber_m * 0.5) best = recent;
  }
  return best;
}

namespace {

/// The samples of one fit, oldest first.
using Window = std::array<const JogSample*, kMaxFitWindow>;

/// Eq. 1 in the TCP metric: M = Jv'Jv + L^2 Jw'Jw (+ table, + floor), factored M = U'U.
Eigen::LLT<MatJ> joint_metric(const JogIdentifier::Jacobian& J, const JogFitConfig& config) {
  const Scalar L = config.rotation_length_m;
  MatJ Mq = MatJ::Zero();
  const Eigen::Matrix<Scalar, 3, 6> Jv = J.topRows<3>();
  const Eigen::Matrix<Scalar, 3, 6> Jw = J.bottomRows<3>();
  Mq.topLeftCorner<6, 6>() = Jv.transpose() * Jv + (L * L) * (Jw.transpose() * Jw);
  Mq(6, 6) = config.table_length_m * config.table_length_m;
  for (int j = 0; j < kJ; ++j) {
    Mq(j, j) += config.joint_floor_m_per_rad * config.joint_floor_m_per_rad;
    // An absent joint: pinned, never part of a direction.
    if (static_cast<std::size_t>(j) >= config.dof) {
      Mq.row(j).setZero();
      Mq.col(j).setZero();
      Mq(j, j) = 1.0;
    }
  }
  if (!Mq.allFinite()) Mq = MatJ::Identity();
  return Eigen::LLT<MatJ>(Mq);
}

/// Eq. 1: the joint displacements from the oldest sample, y = U q, on one line.
LineFit<kJ> fit_joint_line(const Window& win, std::size_t n, const MatJ& U,
                           const JogFitConfig& config) {
  std::array<VecJ, kMaxFitWindow> yq;
  for (auto& v : yq) v.setZero();
  const JointArray& q0 = win[0]->q_rad;
  for (std::size_t k = 0; k < n; ++k) {
    VecJ dq = VecJ::Zero();
    for (std::size_t j = 0; j < config.dof; ++j) dq(static_cast<int>(j)) = win[k]->q_rad[j] - q0[j];
    yq[k] = U * dq;
  }
  LineFit<kJ> lj;
  fit_line<kJ>(yq.data(), nullptr, n, config.huber_m, config.irls_iterations, lj);
  return lj;
}

/// Eq. 2: y = [p ; L * log(R R_ref^-1)] on one line, the table held still (its spread about
/// table_mean counts as residual).
LineFit<6> fit_cartesian_line(const Window& win, std::size_t n, const JogSample& ref,
                              Scalar table_mean, const JogFitConfig& config) {
  const Scalar L = config.rotation_length_m;
  std::array<Vec6, kMaxFitWindow> yc;
  for (auto& v : yc) v.setZero();
  std::array<Scalar, kMaxFitWindow> table_sq{};
  const Quat R_ref_inv = ref.tool_R.normalized().conjugate();
  for (std::size_t k = 0; k < n; ++k) {
    const JogSample& s = *win[k];
    yc[k].head<3>() = s.tool_p_m - ref.tool_p_m;
    yc[k].tail<3>() = L * log_so3(s.tool_R * R_ref_inv);
    const Scalar dt = config.dof > 6 ? config.table_length_m * (s.q_rad[6] - table_mean) : 0.0;
    table_sq[k] = dt * dt;
  }
  LineFit<6> lc;
  fit_line<6>(yc.data(), table_sq.data(), n, config.huber_m, config.irls_iterations, lc);
  return lc;
}

/// The Cartesian model's pose and direction now, s_now along the fitted line.
void place_cartesian(const LineFit<6>& lc, Scalar s_now, const JogSample& ref,
                     const JogSample& newest, Scalar table_mean, Scalar L, JogEstimate& out) {
  const Vec6 y_now = lc.centre + s_now * lc.dir;
  out.p_now_m = ref.tool_p_m + y_now.head<3>();
  out.R_now = (exp_so3(y_now.tail<3>() / L) * ref.tool_R).normalized();
  out.dp_dsigma = lc.dir.head<3>();
  const Vec3 wdir = lc.dir.tail<3>() / L;  // rad per m of sigma
  const Scalar wn = wdir.norm();
  out.dtheta_dsigma = wn;
  out.axis = wn > 1e-9 ? Vec3(wdir / wn) : Vec3::UnitZ();
  out.table_rad = table_mean;
  out.q_now_rad = newest.q_rad;
  out.q_now_rad[6] = table_mean;
}

}  // namespace

void JogIdentifier::fit(std::size_t n, const Jacobian& J, JogEstimate& out) const noexcept {
  const std::size_t first = count_ - n;
  const std::size_t dof = config_.dof;
  const Scalar L = config_.rotation_length_m;
  const JogSample& newest = at(count_ - 1);
  const JogSample& ref = at(first + n / 2);  // rotation reference: window middle
  Window win{};
  for (std::size_t k = 0; k < n; ++k) win[k] = &at(first + k);

  std::array<Scalar, kMaxFitWindow> tau{};
  for (std::size_t k = 0; k < n; ++k)
    tau[k] = static_cast<Scalar>(win[k]->time_ns - newest.time_ns) * 1e-9;

  out = JogEstimate{};
  out.samples = n;
  out.time_ns = newest.time_ns;
  out.q_now_rad = newest.q_rad;
  out.p_now_m = newest.tool_p_m;
  out.R_now = newest.tool_R;
  out.table_rad = newest.q_rad[6];

  const Eigen::LLT<MatJ> llt = joint_metric(J, config_);
  const LineFit<kJ> lj = fit_joint_line(win, n, llt.matrixU(), config_);
  out.loss_joint_m = lj.loss;
  Scalar table_mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) table_mean += win[k]->q_rad[6];
  table_mean /= static_cast<Scalar>(n);
  const LineFit<6> lc = fit_cartesian_line(win, n, ref, table_mean, config_);
  out.loss_cart_m = lc.loss;

  // Ties go to the Cartesian model: a pure tool rotation makes the joints move on a slightly
  // curved path that a joint line also fits to within the vibration, and both predict alike.
  const bool joint = !(lc.loss < config_.cartesian_bias * lj.loss);
  out.model = joint ? JogModel::Joint : JogModel::Cartesian;
  const Scalar* sig = joint ? lj.sigma.data() : lc.sigma.data();
  const Scalar* w = joint ? lj.weight.data() : lc.weight.data();
  // Speed and acceleration from the newest samples only: a jog's trapezoid has corners that a
  // quadratic over the whole window would smear into a wrong acceleration.
  Scalar s_now = 0.0, v = 0.0, a = 0.0;
  const std::size_t m = std::clamp<std::size_t>(config_.speed_window, 3, n);
  fit_speed(tau.data() + (n - m), sig + (n - m), w + (n - m), m, s_now, v, a);
  out.speed_m_s = std::max(v, 0.0);
  out.accel_m_s2 = a;
  out.travel_m = sig[n - 1] - sig[0];

  if (joint) {
    const JointArray& q0 = win[0]->q_rad;
    const VecJ dq_now = llt.matrixU().solve(lj.centre + s_now * lj.dir);
    const VecJ dq_ds = llt.matrixU().solve(lj.dir);
    for (std::size_t j = 0; j < dof; ++j) {
      out.q_now_rad[j] = q0[j] + dq_now(static_cast<int>(j));
      out.dq_dsigma[j] = dq_ds(static_cast<int>(j));
    }
  } else {
    place_cartesian(lc, s_now, ref, newest, table_mean, L, out);
  }
  // Standstill: judged over the whole window (a straight-line fit of sigma), where vibration
  // averages out; the newest samples alone would see its 12 Hz swing as speed.
  Scalar s_full = 0.0, v_full = 0.0, a_unused = 0.0;
  fit_speed(tau.data(), sig, w, n, s_full, v_full, a_unused, false);
  if (out.travel_m < config_.standstill_travel_m &&
      std::abs(v_full) < config_.standstill_speed_m_s) {
    out.model = JogModel::Standstill;
    out.speed_m_s = 0.0;
    out.accel_m_s2 = 0.0;
  }
}

}  // namespace vigil::watchdog
