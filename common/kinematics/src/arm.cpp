// Viper-class arm: DH forward kinematics, geometric Jacobian, closed-form IK with refinement.
#include "vigil/kinematics/arm.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace vigil::kinematics {

const char* to_string(IkStatus s) noexcept {
  switch (s) {
    case IkStatus::Ok:
      return "Ok";
    case IkStatus::Unreachable:
      return "Unreachable";
    case IkStatus::Singular:
      return "Singular";
    case IkStatus::OutOfLimits:
      return "OutOfLimits";
  }
  return "Unknown";
}

namespace {

using Mat6 = Eigen::Matrix<Scalar, 6, 6>;
using Vec6 = Eigen::Matrix<Scalar, 6, 1>;

// Exact cos/sin of the fixed twists (-90, 0, -90, -90, +90, 0) deg.
constexpr std::array<Scalar, kArmJoints> kCosAlpha{0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
constexpr std::array<Scalar, kArmJoints> kSinAlpha{-1.0, 0.0, -1.0, -1.0, 1.0, 0.0};
constexpr Scalar kTwoPi = 2.0 * kPi;

struct Lengths {
  std::array<Scalar, kArmJoints> a, d;
};

Lengths lengths(const DhParams& p) noexcept {
  return Lengths{{p.a1, p.a2, p.a3, 0.0, 0.0, 0.0}, {p.d1, 0.0, 0.0, p.d4, 0.0, p.d6}};
}

// Classic DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha_i).
Iso3 dh_link(int i, Scalar theta, const Lengths& L) noexcept {
  const auto k = static_cast<std::size_t>(i);
  const Scalar ct = std::cos(theta), st = std::sin(theta);
  const Scalar ca = kCosAlpha[k], sa = kSinAlpha[k];
  Iso3 T;
  T.matrix() << ct, -st * ca, st * sa, L.a[k] * ct,  //
      st, ct * ca, -ct * sa, L.a[k] * st,            //
      0.0, sa, ca, L.d[k],                           //
      0.0, 0.0, 0.0, 1.0;
  return T;
}

// All DH frames 0..6 in the base frame.
void base_frames(const DhParams& p, const ArmJoints& q,
                 std::array<Iso3, kArmJoints + 1>& F) noexcept {
  const Lengths L = lengths(p);
  F[0] = Iso3::Identity();
  for (int i = 0; i < static_cast<int>(kArmJoints); ++i) {
    const auto k = static_cast<std::size_t>(i);
    F[k + 1] = F[k] * dh_link(i, q[k] + p.theta_offset[k], L);
  }
}

// Rotation vector (axis * angle) of R, robust near 0 and pi.
Vec3 rotation_vector(const Mat3& R) noexcept {
  Quat qr(R);
  if (qr.w() < 0.0) qr.coeffs() = -qr.coeffs();
  const Scalar n = qr.vec().norm();
  if (n < 1e-15) return 2.0 * qr.vec();
  return (2.0 * std::atan2(n, qr.w()) / n) * qr.vec();
}

// Geometric Jacobian of the point p (base frame) for the given frames.
Mat6 jacobian_at(const std::array<Iso3, kArmJoints + 1>& F, const Vec3& p) noexcept {
  Mat6 J;
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    const Vec3 z = F[i].linear().col(2);
    const Vec3 o = F[i].translation();
    J.block<3, 1>(0, static_cast<Eigen::Index>(i)) = z.cross(p - o);
    J.block<3, 1>(3, static_cast<Eigen::Index>(i)) = z;
  }
  return J;
}

// Wraps to [-pi, pi) (finite input; cheaper than std::remainder in the IK's inner loops).
Scalar wrap_pi(Scalar x) noexcept { return x - kTwoPi * std::floor((x + kPi) / kTwoPi); }

bool finite(const ArmJoints& q) noexcept {
  return std::all_of(q.begin(), q.end(), [](Scalar v) { return std::isfinite(v); });
}

// Pose error of the flange against T06 (base frame), as a 6-vector (position; rotation).
Vec6 flange_error(const DhParams& p, const ArmJoints& q, const Iso3& T06,
                  std::array<Iso3, kArmJoints + 1>& F) noexcept {
  base_frames(p, q, F);
  Vec6 e;
  e.head<3>() = T06.translation() - F[6].translation();
  e.tail<3>() = rotation_vector(T06.linear() * F[6].linear().transpose());
  return e;
}

// Bounded damped Newton refinement; true when the residual is accepted.
bool refine(const DhParams& p, const Iso3& T06, ArmJoints& q, bool exact) noexcept {
  if (exact) return true;
  std::array<Iso3, kArmJoints + 1> F;
  constexpr Scalar kDone = 1e-14;
  {
    // Cheap first check (the closed form is usually exact to rounding): ||dR||_F ~ sqrt(2) angle.
    const Lengths L = lengths(p);
    Iso3 T = dh_link(0, q[0] + p.theta_offset[0], L);
    for (int i = 1; i < static_cast<int>(kArmJoints); ++i) {
      const auto k = static_cast<std::size_t>(i);
      T = T * dh_link(i, q[k] + p.theta_offset[k], L);
    }
    const Scalar ep = (T06.translation() - T.translation()).norm();
    const Scalar er = (T06.linear() - T.linear()).norm();
    if (!std::isfinite(ep) || !std::isfinite(er)) return false;
    if (ep < 1e-12 && er < 1e-12) return true;
  }
  constexpr Scalar kLambda2 = 1e-10;
  for (int step = 0; step <= kIkMaxNewtonSteps; ++step) {
    const Vec6 e = flange_error(p, q, T06, F);
    if (!e.allFinite()) return false;
    const Scalar ep = e.head<3>().norm(), er = e.tail<3>().norm();
    if ((ep < kDone && er < kDone) || step == kIkMaxNewtonSteps) {
      return ep < kIkAcceptPositionM && er < kIkAcceptRotationRad;
    }
    const Mat6 J = jacobian_at(F, F[6].translation());
    const Mat6 A = J * J.transpose() + kLambda2 * Mat6::Identity();
    const Vec6 dq = J.transpose() * A.ldlt().solve(e);
    if (!dq.allFinite()) return false;
    for (std::size_t i = 0; i < kArmJoints; ++i) q[i] += dq[static_cast<Eigen::Index>(i)];
  }
  return false;
}

struct Candidate {
  ArmJoints q{};
  bool singular = false;
  bool exact = false;  ///< closed form reproduces the pose to rounding: no refinement needed
};

// Singular (status) within the documented thresholds; the free angle is taken from the seed
// only where the closed form is numerically degenerate (below kDegenerate): in between, atan2
// is still exact for the pose (the pose barely depends on the ill-conditioned angle).
constexpr Scalar kDegenerate = 1e-12;

// Joint 1 of a branch and the wrist centre in the plane of links 2 and 3 (frame-1 coordinates).
struct Shoulder {
  Scalar th1, c1, s1;
  Scalar X, Y;
};

// Joints 1..3 of a branch, what is left for the wrist and how well the branch meets the pose.
struct Branch {
  Scalar th1, th2, th3;
  Mat3 M;         ///< R36 target
  Scalar s5;      ///< |sin th5| of that target
  Scalar wc_err;  ///< wrist centre of the branch against the pose's
  bool singular;
};

// One wrist solution: joints 4 and 5 with their cosines and sines.
struct Wrist {
  Scalar th4, th5, c4, s4, c5, s5;
};

// Joint 2 for the elbow angle th3, the wrist target R36 and the branch's wrist centre error.
Branch arm_branch(const DhParams& p, const Mat3& R, const Vec3& pw, const Shoulder& sh,
                  Scalar th3) noexcept {
  const Scalar c1 = sh.c1, s1 = sh.s1;
  const Scalar c3 = std::cos(th3), s3 = std::sin(th3);
  const Scalar A = p.a2 + p.a3 * c3 - p.d4 * s3;
  const Scalar B = p.a3 * s3 + p.d4 * c3;
  const Scalar th2 = std::atan2(sh.Y, sh.X) - std::atan2(B, A);
  // R03 = Rz(th1) Rx(-90) Rz(th2 + th3) Rx(-90) (alpha2 = 0).
  const Scalar c23 = std::cos(th2 + th3), s23 = std::sin(th2 + th3);
  Mat3 R01, R13;
  R01 << c1, 0.0, -s1, s1, 0.0, c1, 0.0, -1.0, 0.0;
  R13 << c23, 0.0, -s23, s23, 0.0, c23, 0.0, -1.0, 0.0;
  const Mat3 M = (R01 * R13).transpose() * R;  // R36 target
  const Scalar s5 = std::sqrt(M(0, 2) * M(0, 2) + M(1, 2) * M(1, 2));
  // Wrist centre of this arm branch (frame-1 plane coordinates back to the base frame).
  const Scalar c2 = std::cos(th2), s2 = std::sin(th2);
  const Scalar Xw = p.a1 + p.a2 * c2 + p.a3 * c23 - p.d4 * s23;
  const Scalar Yw = p.a2 * s2 + p.a3 * s23 + p.d4 * c23;
  const Scalar wc_err = (Vec3(c1 * Xw, s1 * Xw, p.d1 - Yw) - pw).norm();
  return Branch{sh.th1, th2, th3, M, s5, wc_err, false};
}

// Wrist: R36 = Rz(th4) Ry(th5) Rz(th6) (the twists -90/+90 of links 4 and 5 make J5 a y
// rotation). Sines and cosines come straight from M where possible (no trig); at the wrist
// singularity th4 is the free angle. Returns the number of solutions.
int wrist_solutions(const Branch& b, const ArmJoints* seed,
                    const std::array<Scalar, kArmJoints>& off,
                    std::array<Wrist, 2>& wrist) noexcept {
  const Mat3& M = b.M;
  const Scalar s5 = b.s5;
  if (s5 > kDegenerate) {
    const Scalar r5 = std::sqrt(s5 * s5 + M(2, 2) * M(2, 2));
    const Scalar c4 = M(0, 2) / s5, s4 = M(1, 2) / s5;
    const Scalar th4 = std::atan2(M(1, 2), M(0, 2)), th5 = std::atan2(s5, M(2, 2));
    wrist[0] = {th4, th5, c4, s4, M(2, 2) / r5, s5 / r5};
    wrist[1] = {th4 + kPi, -th5, -c4, -s4, M(2, 2) / r5, -s5 / r5};
    return 2;
  }
  const Scalar th4 = (seed != nullptr ? (*seed)[3] : 0.0) + off[3];
  const Scalar c5 = M(2, 2) > 0.0 ? 1.0 : -1.0;
  wrist[0] = {th4, c5 > 0.0 ? 0.0 : kPi, std::cos(th4), std::sin(th4), c5, 0.0};
  return 1;
}

// The candidate of a branch and one of its wrist solutions, appended to out[n] if finite.
void add_candidate(const Branch& b, const Wrist& wv, const std::array<Scalar, kArmJoints>& off,
                   std::array<Candidate, kMaxIkSolutions>& out, std::size_t& n) noexcept {
  // th6 from the rotation left after th4, th5: the roll is exact even where th4 is
  // ill-conditioned; what remains of N beyond Rz(th6) is the closed form's residual.
  Mat3 A;
  A << wv.c4 * wv.c5, -wv.s4, wv.c4 * wv.s5,  //
      wv.s4 * wv.c5, wv.c4, wv.s4 * wv.s5,    //
      -wv.s5, 0.0, wv.c5;
  const Mat3 N = A.transpose() * b.M;
  const Scalar th6 = std::atan2(N(1, 0), N(0, 0));
  const Scalar r6 = std::sqrt(N(0, 0) * N(0, 0) + N(1, 0) * N(1, 0));
  Mat3 Rz6 = Mat3::Identity();
  if (r6 > 0.0)
    Rz6 << N(0, 0) / r6, -N(1, 0) / r6, 0.0, N(1, 0) / r6, N(0, 0) / r6, 0.0, 0.0, 0.0, 1.0;
  const Scalar rot_err = (Rz6 - N).norm();
  const std::array<Scalar, kArmJoints> th{b.th1, b.th2, b.th3, wv.th4, wv.th5, th6};
  Candidate cand;
  cand.singular = b.singular;
  for (std::size_t i = 0; i < kArmJoints; ++i) cand.q[i] = wrap_pi(th[i] - off[i]);
  if (!finite(cand.q)) return;
  cand.exact = b.wc_err < 1e-12 && rot_err < 1e-12;
  if (n < out.size()) out[n++] = cand;
}

// Closed-form branches (before limits and before refinement). The free angle at a singularity
// comes from the seed (or 0). Returns the number of candidates.
std::size_t closed_form(const DhParams& p, const Iso3& T06, const ArmJoints* seed,
                        std::array<Candidate, kMaxIkSolutions>& out) noexcept {
  std::size_t n = 0;
  const auto& off = p.theta_offset;
  const Mat3 R = T06.linear();
  const Vec3 pw = T06.translation() - p.d6 * R.col(2);
  if (!pw.allFinite() || !R.allFinite()) return 0;

  const Scalar rho = std::sqrt(pw.x() * pw.x() + pw.y() * pw.y());
  const bool shoulder_singular = rho < kIkShoulderSingularM;
  const Scalar th1_base = rho < kDegenerate ? (seed != nullptr ? (*seed)[0] : 0.0) + off[0]
                                            : std::atan2(pw.y(), pw.x());

  const Scalar L34sq = p.a3 * p.a3 + p.d4 * p.d4;
  const Scalar L34 = std::sqrt(L34sq);
  const Scalar phi = std::atan2(p.d4, p.a3);
  if (p.a2 <= 0.0 || L34 <= 0.0) return 0;

  for (int s = 0; s < 2; ++s) {
    const Scalar th1 = th1_base + (s == 0 ? 0.0 : kPi);
    const Scalar c1 = std::cos(th1), s1 = std::sin(th1);
    const Scalar X = c1 * pw.x() + s1 * pw.y() - p.a1;
    const Scalar Y = -(pw.z() - p.d1);
    Scalar c = (X * X + Y * Y - p.a2 * p.a2 - L34sq) / (2.0 * p.a2 * L34);
    if (!(c <= 1.0 + 1e-9 && c >= -1.0 - 1e-9)) continue;  // also rejects NaN
    c = std::clamp(c, -1.0, 1.0);
    const Scalar ac = std::acos(c);
    const Shoulder sh{th1, c1, s1, X, Y};
    for (int e = 0; e < 2; ++e) {
      if (e == 1 && ac == 0.0) break;  // elbow stretched or folded: one solution
      Branch b = arm_branch(p, R, pw, sh, -phi + (e == 0 ? ac : -ac));
      b.singular = shoulder_singular || b.s5 <= kIkWristSingularSin;
      std::array<Wrist, 2> wrist{};
      const int wrist_count = wrist_solutions(b, seed, off, wrist);
      for (int w = 0; w < wrist_count; ++w)
        add_candidate(b, wrist[static_cast<std::size_t>(w)], off, out, n);
    }
  }
  return n;
}

// Moves each joint value by multiples of 2*pi into [lo, hi], choosing the copy nearest
// `target`. False when no copy is within limits.
bool place_in_limits(ArmJoints& q, const ArmJoints& lo, const ArmJoints& hi,
                     const ArmJoints& target) noexcept {
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    bool found = false;
    Scalar best = 0.0, best_d = 0.0;
    for (int k = -3; k <= 3; ++k) {
      const Scalar v = q[i] + kTwoPi * static_cast<Scalar>(k);
      if (v < lo[i] || v > hi[i]) continue;
      const Scalar d = std::abs(v - target[i]);
      if (!found || d < best_d) {
        found = true;
        best = v;
        best_d = d;
      }
    }
    if (!found) return false;
    q[i] = best;
  }
  return true;
}

bool same(const ArmJoints& a, const ArmJoints& b) noexcept {
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    if (std::abs(a[i] - b[i]) > 1e-9) return false;
  }
  return true;
}

}  // namespace

Iso3 ArmKinematics::base_flange(const ArmJoints& q) const noexcept {
  const Lengths L = lengths(dh);
  Iso3 T = Iso3::Identity();
  for (int i = 0; i < static_cast<int>(kArmJoints); ++i) {
    const auto k = static_cast<std::size_t>(i);
    T = T * dh_link(i, q[k] + dh.theta_offset[k], L);
  }
  return T;
}

Iso3 ArmKinematics::flange_pose(const ArmJoints& q) const noexcept {
  return T_world_base * base_flange(q);
}

Iso3 ArmKinematics::tool_pose(const ArmJoints& q) const noexcept {
  return flange_pose(q) * T_flange_tool;
}

Iso3 ArmKinematics::frame(const ArmJoints& q, int i) const noexcept {
  const Lengths L = lengths(dh);
  const int n = std::clamp(i, 0, static_cast<int>(kArmJoints));
  Iso3 T = T_world_base;
  for (int k = 0; k < n; ++k) {
    const auto u = static_cast<std::size_t>(k);
    T = T * dh_link(k, q[u] + dh.theta_offset[u], L);
  }
  return T;
}

Eigen::Matrix<Scalar, 6, 6> ArmKinematics::jacobian(const ArmJoints& q) const noexcept {
  std::array<Iso3, kArmJoints + 1> F;
  base_frames(dh, q, F);
  for (auto& f : F) f = T_world_base * f;
  const Vec3 p = (F[6] * T_flange_tool).translation();
  return jacobian_at(F, p);
}

Scalar ArmKinematics::manipulability(const ArmJoints& q) const noexcept {
  const Mat6 J = jacobian(q);
  const Scalar det = (J * J.transpose()).determinant();
  return det > 0.0 ? std::sqrt(det) : 0.0;
}

bool ArmKinematics::within_limits(const ArmJoints& q) const noexcept {
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    if (!std::isfinite(q[i]) || q[i] < q_min[i] || q[i] > q_max[i]) return false;
  }
  return true;
}

void ArmKinematics::pose_error(const Iso3& a, const Iso3& b, Scalar& pos_m,
                               Scalar& rot_rad) noexcept {
  pos_m = (a.translation() - b.translation()).norm();
  rot_rad = rotation_vector(a.linear().transpose() * b.linear()).norm();
}

IkSolutions ArmKinematics::solve(const Iso3& T_world_tool) const noexcept {
  IkSolutions result;
  const Iso3 T06 = T_world_base.inverse() * T_world_tool * T_flange_tool.inverse();
  std::array<Candidate, kMaxIkSolutions> cand;
  const std::size_t n = closed_form(dh, T06, nullptr, cand);
  if (n == 0) {
    result.status = IkStatus::Unreachable;
    return result;
  }
  const ArmJoints zero{};
  bool singular = false;
  std::size_t verified = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ArmJoints q = cand[i].q;
    if (!refine(dh, T06, q, cand[i].exact)) continue;
    for (auto& v : q) v = wrap_pi(v);
    ++verified;
    if (!place_in_limits(q, q_min, q_max, zero)) continue;
    bool dup = false;
    for (const ArmJoints& o : result.q) dup = dup || same(o, q);
    if (dup) continue;
    if (!result.q.push_back(q)) break;
    singular = singular || cand[i].singular;
  }
  if (verified == 0) {
    result.status = IkStatus::Unreachable;
  } else if (result.q.empty()) {
    result.status = IkStatus::OutOfLimits;
  } else {
    result.status = singular ? IkStatus::Singular : IkStatus::Ok;
  }
  return result;
}

bool ArmKinematics::solve_nearest(const Iso3& T_world_tool, const ArmJoints& seed, ArmJoints& out,
                                  IkStatus* status) const noexcept {
  const Iso3 T06 = T_world_base.inverse() * T_world_tool * T_flange_tool.inverse();
  std::array<Candidate, kMaxIkSolutions> cand;
  const ArmJoints* seed_ptr = finite(seed) ? &seed : nullptr;
  const ArmJoints zero{};
  const ArmJoints& target = seed_ptr != nullptr ? seed : zero;
  const std::size_t n = closed_form(dh, T06, seed_ptr, cand);
  if (n == 0) {
    if (status != nullptr) *status = IkStatus::Unreachable;
    return false;
  }
  // Rank the in-limit candidates by distance to the seed; refine only until one verifies.
  std::array<Scalar, kMaxIkSolutions> dist{};
  std::array<bool, kMaxIkSolutions> usable{};
  std::size_t in_limits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    usable[i] = place_in_limits(cand[i].q, q_min, q_max, target);
    if (!usable[i]) continue;
    ++in_limits;
    Scalar d = 0.0;
    for (std::size_t k = 0; k < kArmJoints; ++k)
      d += (cand[i].q[k] - target[k]) * (cand[i].q[k] - target[k]);
    dist[i] = d;
  }
  bool found = false, singular = false;
  for (std::size_t round = 0; round < n && !found; ++round) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (usable[i] && (best == n || dist[i] < dist[best])) best = i;
    }
    if (best == n) break;
    usable[best] = false;
    ArmJoints q = cand[best].q;
    if (!refine(dh, T06, q, cand[best].exact) || !place_in_limits(q, q_min, q_max, target))
      continue;
    found = true;
    out = q;
    singular = cand[best].singular;
  }
  if (status != nullptr) {
    *status = found ? (singular ? IkStatus::Singular : IkStatus::Ok)
                    : (in_limits == 0 ? IkStatus::OutOfLimits : IkStatus::Unreachable);
  }
  return found;
}

}  // namespace vigil::kinematics
