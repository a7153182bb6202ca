#include "vigil/planner/scan_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace vigil::planner {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Moves q[j] by multiples of 2 pi towards ref[j] while staying within the limits.
void unwrap_towards(ArmJoints& q, const ArmJoints& ref, const kinematics::ArmKinematics& arm) {
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    Scalar best = q[j];
    for (int k = -2; k <= 2; ++k) {
      const Scalar c = q[j] + 2.0 * kPi * k;
      if (c < arm.q_min[j] || c > arm.q_max[j]) continue;
      if (std::abs(c - ref[j]) < std::abs(best - ref[j])) best = c;
    }
    q[j] = best;
  }
}

/// Time the slowest joint needs at full speed, s.
Scalar joint_move_time(const ArmJoints& a, const ArmJoints& b,
                       const kinematics::ArmKinematics& arm) {
  Scalar t = 0.0;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const Scalar v = arm.qd_max[j] > 0.0 ? arm.qd_max[j] : 1.0;
    t = std::max(t, std::abs(a[j] - b[j]) / v);
  }
  return t;
}

}  // namespace

Result<CellGeometry, PlanErrorInfo> CellGeometry::from_cell(const cell::CellModel& cell,
                                                            const std::string& part_link) {
  CellGeometry g;
  g.arm_ = cell.arm;
  g.tree_ = cell.tree;
  g.table_q_ = cell.table_q_index;
  g.home_ = cell.home;
  if (g.table_q_ < 0 || g.table_q_ >= static_cast<int>(kMaxJoints)) {
    return PlanErrorInfo{PlanError::InvalidArgument,
                         cell.urdf_file.string() + ": the cell has no rotary table joint"};
  }
  g.part_link_ = cell.link_index(part_link);
  if (g.part_link_ < 0) {
    return PlanErrorInfo{PlanError::InvalidArgument, cell.urdf_file.string() + ": no link named '" +
                                                         part_link + "' (the scanned part)"};
  }
  for (const kinematics::TreeJoint& j : cell.tree.joints) {
    if (j.q_index == g.table_q_) {
      g.table_min_ = j.lower;
      g.table_max_ = j.upper;
      g.table_speed_ = j.velocity_limit;
    }
  }
  return g;
}

Iso3 CellGeometry::T_world_part(Scalar theta_rad) const noexcept {
  JointArray q = home_;
  q[static_cast<std::size_t>(table_q_)] = theta_rad;
  kinematics::LinkPoses poses;
  tree_.forward(q, poses);
  return poses[static_cast<std::size_t>(part_link_)];
}

JointArray CellGeometry::joints(const ArmJoints& arm_q, Scalar theta_rad) const noexcept {
  JointArray q = home_;
  std::copy(arm_q.begin(), arm_q.end(), q.begin());
  q[static_cast<std::size_t>(table_q_)] = theta_rad;
  return q;
}

BranchMaps build_maps(const CellGeometry& cell, const ScanPath& scan, std::size_t rows,
                      ConstraintSet& constraints, const Progress& progress) {
  BranchMaps out;
  const std::size_t cols = scan.size();
  out.branch.assign(kArmBranches, ConfigMap(rows, cols, 0.0F));
  const Scalar dtheta = 2.0 * kPi / static_cast<Scalar>(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    const Scalar theta = static_cast<Scalar>(r) * dtheta;
    const Iso3 T_world_part = cell.T_world_part(theta);
    for (std::size_t c = 0; c < cols; ++c) {
      const kinematics::IkSolutions sols = cell.arm().solve(T_world_part * scan.T_part_tool[c]);
      ++out.ik_calls;
      for (const ArmJoints& s : sols.q) {
        const int b = arm_posture(cell.arm(), s).branch;
        float& cell_f = out.branch[static_cast<std::size_t>(b)].at(r, c);
        const ConstraintSet::Value v = constraints.evaluate(cell.joints(s, theta), cell_f);
        ++out.evaluations;
        if (v.exact && v.f > 0.0) ++out.full_evaluations;
        if (v.exact && static_cast<float>(v.f) > cell_f) cell_f = static_cast<float>(v.f);
      }
    }
    if (progress) progress("map", r + 1, rows);
  }
  out.best = ConfigMap::max_of(out.branch);
  return out;
}

Result<JointPath, PlanErrorInfo> joint_path(const CellGeometry& cell, const ScanPath& scan,
                                            const std::vector<Scalar>& theta_rad, int branch,
                                            ConstraintSet& constraints) {
  if (theta_rad.size() != scan.size()) {
    return PlanErrorInfo{PlanError::InvalidArgument, "table path and scan differ in length"};
  }
  JointPath out;
  out.min_f = std::numeric_limits<Scalar>::infinity();
  ArmJoints prev{};
  for (std::size_t t = 0; t < scan.size(); ++t) {
    const Scalar theta = theta_rad[t];
    const kinematics::IkSolutions sols =
        cell.arm().solve(cell.T_world_part(theta) * scan.T_part_tool[t]);
    bool found = false;
    ArmJoints best{};
    Scalar best_key = std::numeric_limits<Scalar>::infinity();
    for (ArmJoints s : sols.q) {
      if (branch >= 0 && arm_posture(cell.arm(), s).branch != branch) continue;
      Scalar key = 0.0;
      if (t == 0) {
        key = -constraints.evaluate(cell.joints(s, theta)).f;  // best f first
      } else {
        unwrap_towards(s, prev, cell.arm());
        key = joint_move_time(prev, s, cell.arm());  // continuity
      }
      if (key < best_key) {
        best_key = key;
        best = s;
        found = true;
      }
    }
    if (!found) {
      std::ostringstream os;
      os << "step " << t << ": no IK solution on branch " << branch << " ("
         << (branch >= 0 ? branch_name(branch) : std::string("any")) << ") at table angle "
         << rad2deg(theta) << " deg";
      return PlanErrorInfo{PlanError::NoPath, os.str()};
    }
    const JointArray q = cell.joints(best, theta);
    const Scalar f = constraints.evaluate(q).f;
    out.q.push_back(q);
    out.f.push_back(f);
    if (f < out.min_f) {
      out.min_f = f;
      out.min_f_step = t;
    }
    prev = best;
  }
  return out;
}

PathClearance check_clearance(DistanceProvider& distances, const std::vector<JointArray>& q,
                              std::size_t subsamples) {
  PathClearance out;
  out.min_distance_m = std::numeric_limits<Scalar>::infinity();
  const auto pairs = distances.pairs();
  std::vector<Scalar> d(pairs.size());
  const std::size_t sub = std::max<std::size_t>(subsamples, 1);
  auto sample = [&](const JointArray& qs, std::size_t step) {
    ++out.samples;
    if (!distances.distances(qs, d)) {
      out.query_failed = true;
      out.min_distance_m = std::min<Scalar>(out.min_distance_m, 0.0);
      ++out.below_d_low;
      return;
    }
    bool low = false;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      low = low || d[i] < pairs[i].d_low_m;
      if (d[i] < out.min_distance_m) {
        out.min_distance_m = d[i];
        out.min_step = step;
        out.min_pair = pairs[i].name;
      }
    }
    if (low) ++out.below_d_low;
  };
  for (std::size_t t = 0; t + 1 < q.size(); ++t) {
    for (std::size_t k = 0; k < sub; ++k) {
      const Scalar s = static_cast<Scalar>(k) / static_cast<Scalar>(sub);
      JointArray qs{};
      for (std::size_t j = 0; j < kMaxJoints; ++j) qs[j] = q[t][j] + s * (q[t + 1][j] - q[t][j]);
      sample(qs, t);
    }
  }
  if (!q.empty()) sample(q.back(), q.size() - 1);
  return out;
}

Result<Transit, PlanErrorInfo> plan_transit(const CellGeometry& cell, DistanceProvider& distances,
                                            const JointArray& from, const JointArray& to,
                                            const Iso3& T_world_tool_to, int branch,
                                            Scalar margin_m) {
  const auto ti = static_cast<std::size_t>(cell.table_q_index());
  JointArray turned = from;
  turned[ti] = to[ti];
  ArmJoints to_arm{};
  std::copy_n(to.begin(), kArmJoints, to_arm.begin());
  // Via candidates: lift (world z) and back-off (along -view), simplest first.
  static constexpr std::array<std::array<Scalar, 2>, 9> kOffsets{{{0.0, 0.0},
                                                                  {0.10, 0.0},
                                                                  {0.0, 0.10},
                                                                  {0.10, 0.10},
                                                                  {0.20, 0.0},
                                                                  {0.20, 0.10},
                                                                  {0.10, 0.20},
                                                                  {0.20, 0.20},
                                                                  {0.30, 0.15}}};
  // A start pose that is itself too close blocks every move from it: say so rather than blame
  // the path (a cell whose new body overlaps the home pose).
  const PathClearance at_start = check_clearance(distances, {from}, 1);
  if (at_start.query_failed || at_start.min_distance_m < margin_m) {
    std::ostringstream os;
    if (at_start.query_failed) {
      os << "the start pose cannot be checked (geometry query failed)";
    } else {
      os << "the start pose itself is blocked: " << 1000.0 * at_start.min_distance_m
         << " mm clearance (" << at_start.min_pair << "), below the " << 1000.0 * margin_m
         << " mm transit margin";
    }
    return PlanErrorInfo{PlanError::NoPath, os.str()};
  }
  std::string best_why = "no via point keeps the clearance margin";
  Scalar best_clear = -std::numeric_limits<Scalar>::infinity();
  for (const auto& off : kOffsets) {
    Transit tr;
    if (turned != from) tr.q.push_back(turned);
    if (off[0] != 0.0 || off[1] != 0.0) {
      Iso3 T = T_world_tool_to;
      T.translation() += Vec3::UnitZ() * off[0] - T.linear().col(2) * off[1];
      const kinematics::IkSolutions sols = cell.arm().solve(T);
      bool found = false;
      ArmJoints via{};
      Scalar best_t = std::numeric_limits<Scalar>::infinity();
      for (ArmJoints s : sols.q) {
        if (branch >= 0 && arm_posture(cell.arm(), s).branch != branch) continue;
        unwrap_towards(s, to_arm, cell.arm());
        const Scalar t = joint_move_time(s, to_arm, cell.arm());
        if (t < best_t) {
          best_t = t;
          via = s;
          found = true;
        }
      }
      if (!found) continue;
      tr.q.push_back(cell.joints(via, to[ti]));
    }
    tr.q.push_back(to);
    std::vector<JointArray> chain{from};
    chain.insert(chain.end(), tr.q.begin(), tr.q.end());
    tr.clearance = check_clearance(distances, chain, 48);
    if (!tr.clearance.query_failed && tr.clearance.min_distance_m >= margin_m) return tr;
    if (tr.clearance.min_distance_m > best_clear) {
      best_clear = tr.clearance.min_distance_m;
      std::ostringstream os;
      os << "no transit (direct or via a lifted / backed-off point) keeps " << 1000.0 * margin_m
         << " mm of clearance (best " << 1000.0 * best_clear << " mm, " << tr.clearance.min_pair
         << ")";
      best_why = os.str();
    }
  }
  return PlanErrorInfo{PlanError::NoPath, best_why};
}

namespace {

/// Ray Shooting (and the DP) on branch b's map into bp; the lattice's units go into plan. An
/// error only when the settings are unusable (bad lattice, DP too large); a branch without a
/// path is bp.failure.
Status<PlanErrorInfo> plan_branch(int b, const PlanSettings& settings, const Progress& progress,
                                  ScanPlan& plan, BranchPlan& bp) {
  bp.branch = b;
  const ConfigMap& map = plan.maps.branch[static_cast<std::size_t>(b)];
  if (map.max_value() <= 0.0F) {
    bp.failure = "no reachable pose on this branch";
    return {};
  }
  auto lattice =
      TableLattice::make(map, plan.scan.dt_s, settings.substeps, settings.table, settings.weights);
  if (!lattice) return lattice.error();
  plan.delta_rad = lattice->delta_rad();
  plan.v_max = lattice->v_max();
  plan.n_max = lattice->n_max();
  auto t0 = std::chrono::steady_clock::now();
  auto ray = ray_shoot(*lattice, settings.ray);
  bp.ray_ms = ms_since(t0);
  plan.ray_ms_total += bp.ray_ms;
  if (!ray) {
    bp.failure = ray.error().message;
  } else {
    bp.feasible = true;
    bp.ray = std::move(ray).value();
    bp.ray_min_map_f = path_min_map_f(*lattice, bp.ray.p);
  }
  if (settings.run_dp && bp.feasible) {
    if (progress) progress("dp", static_cast<std::size_t>(b), kArmBranches);
    t0 = std::chrono::steady_clock::now();
    auto dp = optimum_dp(*lattice, settings.dp);
    bp.dp_ms = ms_since(t0);
    plan.dp_ms_total += bp.dp_ms;
    if (dp) {
      bp.dp = std::move(dp).value();
    } else if (dp.error().code == PlanError::TooLarge) {
      return dp.error();
    }
  }
  return {};
}

/// Cheapest feasible branch whose joint path works out at the exact table angles: sets
/// plan.chosen and the paths, else plan.failure.
void choose_branch(const CellGeometry& cell, ConstraintSet& constraints, ScanPlan& plan) {
  std::vector<std::size_t> order(plan.branches.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto& A = plan.branches[a];
    const auto& B = plan.branches[b];
    if (A.feasible != B.feasible) return A.feasible;
    return A.ray.cost < B.ray.cost;
  });
  std::string why = "no IK branch has a path from the start column to the end column";
  for (std::size_t i : order) {
    const BranchPlan& bp = plan.branches[i];
    if (!bp.feasible) break;
    std::vector<Scalar> theta(bp.ray.p.size());
    for (std::size_t t = 0; t < theta.size(); ++t) theta[t] = bp.ray.p[t] * plan.delta_rad;
    auto jp = joint_path(cell, plan.scan, theta, bp.branch, constraints);
    if (!jp) {
      why = jp.error().message;
      continue;
    }
    plan.chosen = static_cast<int>(i);
    plan.joints = std::move(jp).value();
    plan.theta_rad = std::move(theta);
    if (bp.dp) {
      plan.dp_theta_rad.resize(bp.dp->p.size());
      for (std::size_t t = 0; t < bp.dp->p.size(); ++t) {
        plan.dp_theta_rad[t] = bp.dp->p[t] * plan.delta_rad;
      }
    }
    return;
  }
  plan.failure = why;
}

}  // namespace

Result<ScanPlan, PlanErrorInfo> plan_scan(const CellGeometry& cell, const PlanSettings& settings,
                                          ConstraintSet& constraints, const Progress& progress) {
  auto scan = make_scan(settings.scan);
  if (!scan) return PlanErrorInfo{PlanError::InvalidArgument, "scan: " + scan.error().message};
  if (settings.theta_rows < 8 || settings.theta_rows > 7200) {
    return PlanErrorInfo{PlanError::InvalidArgument, "theta rows must be in [8, 7200]"};
  }
  ScanPlan plan;
  plan.scan = std::move(scan).value();
  const auto t0 = std::chrono::steady_clock::now();
  plan.maps = build_maps(cell, plan.scan, settings.theta_rows, constraints, progress);
  plan.map_ms = ms_since(t0);
  for (int b = 0; b < kArmBranches; ++b) {
    if (settings.branch >= 0 && b != settings.branch) continue;
    BranchPlan bp;
    auto st = plan_branch(b, settings, progress, plan, bp);
    if (!st) return st.error();
    plan.branches.push_back(std::move(bp));
  }
  choose_branch(cell, constraints, plan);
  return plan;
}

}  // namespace vigil::planner
