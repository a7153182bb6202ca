// Scene construction and the clearance query (sphere, box, exact).
#include "vigil/geometry/scene.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::geometry {

namespace {

using GE = GeometryResultError;

bool valid_thresholds(Scalar lo, Scalar hi) {
  return std::isfinite(lo) && std::isfinite(hi) && lo <= hi;
}

}  // namespace

Result<int, GE> Scene::add_body(std::string name, int link, ConvexShape shape,
                                const Iso3& T_link_body, bool moving) {
  if (bodies_.size() >= kMaxBodies) {
    return GE{GeometryError::TooManyBodies,
              "body '" + name + "': more than kMaxBodies = " + std::to_string(kMaxBodies)};
  }
  if (link < 0 || static_cast<std::size_t>(link) >= kMaxLinks) {
    return GE{GeometryError::BadLink, "body '" + name + "': link index " + std::to_string(link)};
  }
  if (!shape.valid()) return GE{GeometryError::InvalidShape, "body '" + name + "': invalid shape"};
  SceneBody b;
  b.name = std::move(name);
  b.link = link;
  b.moving = moving;
  b.bounds = compute_bounds(shape);
  b.shape = std::move(shape);
  b.T_link_body = T_link_body;
  b.sphere_link = {T_link_body * b.bounds.sphere.centre, b.bounds.sphere.radius};
  sphere_radius_[bodies_.size()] = b.bounds.sphere.radius;
  if (!moving) {
    (void)static_bodies_.push_back(static_cast<std::uint16_t>(bodies_.size()));
    static_link_placed_[static_cast<std::size_t>(link)] = false;  // place the new body too
  }
  bodies_.push_back(std::move(b));
  if (link_names_.size() <= static_cast<std::size_t>(link)) {
    link_names_.resize(static_cast<std::size_t>(link) + 1);
  }
  return static_cast<int>(bodies_.size() - 1);
}

Result<int, GE> Scene::add_pair(int a, int b) {
  const auto n = static_cast<int>(bodies_.size());
  if (a < 0 || b < 0 || a >= n || b >= n || a == b) {
    return GE{GeometryError::UnknownPair,
              "pair (" + std::to_string(a) + ", " + std::to_string(b) + "): no such bodies"};
  }
  if (pairs_.size() >= kMaxPairs) {
    return GE{GeometryError::TooManyPairs, "more than kMaxPairs = " + std::to_string(kMaxPairs)};
  }
  ScenePair p;
  p.body_a = static_cast<std::uint16_t>(a);
  p.body_b = static_cast<std::uint16_t>(b);
  p.link_a = static_cast<std::int16_t>(bodies_[static_cast<std::size_t>(a)].link);
  p.link_b = static_cast<std::int16_t>(bodies_[static_cast<std::size_t>(b)].link);
  p.d_low = options_.default_d_low;
  p.d_high = options_.default_d_high;
  pairs_.push_back(p);
  caches_.emplace_back();
  return static_cast<int>(pairs_.size() - 1);
}

Status<GE> Scene::set_pair_thresholds(int pair, Scalar d_low, Scalar d_high) {
  if (pair < 0 || static_cast<std::size_t>(pair) >= pairs_.size()) {
    return GE{GeometryError::UnknownPair, "pair index " + std::to_string(pair)};
  }
  if (!valid_thresholds(d_low, d_high)) {
    return GE{GeometryError::BadThresholds,
              "pair '" + pair_name(pair) + "': need finite d_low <= d_high"};
  }
  pairs_[static_cast<std::size_t>(pair)].d_low = d_low;
  pairs_[static_cast<std::size_t>(pair)].d_high = d_high;
  return {};
}

Status<GE> Scene::set_link_pair_thresholds(const std::string& link_a, const std::string& link_b,
                                           Scalar d_low, Scalar d_high) {
  if (!valid_thresholds(d_low, d_high)) {
    return GE{GeometryError::BadThresholds,
              "links '" + link_a + "'/'" + link_b + "': need finite d_low <= d_high"};
  }
  int hits = 0;
  for (auto& p : pairs_) {
    const std::string& na = link_names_[static_cast<std::size_t>(p.link_a)];
    const std::string& nb = link_names_[static_cast<std::size_t>(p.link_b)];
    if ((na == link_a && nb == link_b) || (na == link_b && nb == link_a)) {
      p.d_low = d_low;
      p.d_high = d_high;
      ++hits;
    }
  }
  if (hits == 0) {
    return GE{GeometryError::UnknownPair,
              "no collision pair between links '" + link_a + "' and '" + link_b + "'"};
  }
  return {};
}

void Scene::set_all_thresholds(Scalar d_low, Scalar d_high) noexcept {
  for (auto& p : pairs_) {
    p.d_low = d_low;
    p.d_high = d_high;
  }
}

int Scene::find_pair(int a, int b) const noexcept {
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const auto& p = pairs_[i];
    if ((p.body_a == a && p.body_b == b) || (p.body_a == b && p.body_b == a)) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::string Scene::pair_name(int pair) const {
  const auto& p = pairs_.at(static_cast<std::size_t>(pair));
  return bodies_[p.body_a].name + " <-> " + bodies_[p.body_b].name;
}

void Scene::reset_warm_starts() noexcept {
  for (auto& c : caches_) c.reset();
}

void Scene::clearance(const JointArray& q, const ClearanceRequest& request,
                      ClearanceResult& result) noexcept {
  tree_.forward(q, poses_);
  clearance_at(poses_, request, result);
}

void Scene::pair_distance(int pair, const kinematics::LinkPoses& T_world_link,
                          const DistanceRequest& request, DistanceResult& result) noexcept {
  if (pair < 0 || static_cast<std::size_t>(pair) >= pairs_.size()) {
    result = DistanceResult{};
    result.status = DistanceStatus::InvalidInput;
    return;
  }
  const ScenePair& p = pairs_[static_cast<std::size_t>(pair)];
  const SceneBody& a = bodies_[p.body_a];
  const SceneBody& b = bodies_[p.body_b];
  distance(a.shape, T_world_link[static_cast<std::size_t>(a.link)] * a.T_link_body, b.shape,
           T_world_link[static_cast<std::size_t>(b.link)] * b.T_link_body, request, result,
           &caches_[static_cast<std::size_t>(pair)]);
}

namespace {

void reset_result(ClearanceResult& result) noexcept {
  result.min_distance = std::numeric_limits<Scalar>::infinity();
  result.min_exact = false;
  result.closest_pair = -1;
  result.closest_status = DistanceStatus::NotRun;
  result.point_a = result.point_b = Vec3::Zero();
  result.collision = false;
  result.early_exit = false;
  result.under_low.clear();
  result.exact_queries = result.sphere_culled = result.box_culled = 0;
}

}  // namespace

void Scene::clearance_at(const kinematics::LinkPoses& T_world_link, const ClearanceRequest& request,
                         ClearanceResult& result) noexcept {
  reset_result(result);
  if (pairs_.empty()) return;
  place_bodies(T_world_link);
  const std::size_t first = sphere_bounds(result);
  overlaps_.clear();
  exact_pass(request, first, result);
  deepest_overlaps(request, result);
  if (result.closest_pair < 0) {
    // Everything culled: the smallest bound stands for the minimum.
    result.closest_pair = static_cast<int>(first);
    result.min_distance = result.pairs[first].distance;
    result.min_exact = false;
  }
}

void Scene::place_bodies(const kinematics::LinkPoses& T_world_link) noexcept {
  const auto place = [&](std::size_t i) {
    const SceneBody& b = bodies_[i];
    T_world_body_[i] = T_world_link[static_cast<std::size_t>(b.link)] * b.T_link_body;
    sphere_world_[i] = T_world_body_[i] * b.bounds.sphere.centre;
  };
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].moving) place(i);
    obb_ready_[i] = false;
  }
  // World-fixed bodies: placed again only where their link's pose differs (exactly) from the
  // one they were placed at, so the result is the same as placing them every query.
  std::array<std::int8_t, kMaxLinks> moved{};  // per link: -1 not compared yet, 0 same, 1 moved
  moved.fill(-1);
  for (const std::uint16_t i : static_bodies_) {
    const auto l = static_cast<std::size_t>(bodies_[i].link);
    if (moved[l] < 0) {
      const bool changed =
          !static_link_placed_[l] || !(static_link_pose_[l].matrix() == T_world_link[l].matrix());
      moved[l] = changed ? 1 : 0;
      static_link_pose_[l] = T_world_link[l];
      static_link_placed_[l] = true;
    }
    if (moved[l] > 0) place(i);
  }
}

std::size_t Scene::sphere_bounds(ClearanceResult& result) noexcept {
  // Sphere pretest for every pair. The pair with the smallest bound goes first, so the running
  // minimum culls the others from the start; the rest follow in list order (a sort costs more
  // than it saves: pairs below d_high are computed whatever the order). The smallest bound is
  // kept in a register and the radii come packed: this loop is what grows with the pairs.
  constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();
  std::size_t first = 0;
  Scalar first_lower = kInf;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const ScenePair& p = pairs_[k];
    const Scalar lower = (sphere_world_[p.body_a] - sphere_world_[p.body_b]).norm() -
                         sphere_radius_[p.body_a] - sphere_radius_[p.body_b];
    const Scalar l = std::isfinite(lower) ? lower : -kInf;
    lower_[k] = l;
    result.pairs[k] = PairDistance{std::max(l, Scalar(0)), DistanceStatus::NotRun, false};
    if (l < first_lower) {
      first_lower = l;
      first = k;
    }
  }
  return first;
}

void Scene::exact_pass(const ClearanceRequest& request, std::size_t first,
                       ClearanceResult& result) noexcept {
  constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();
  // Overlapping pairs first get GJK only; deepest_overlaps computes the depths that matter.
  const bool defer = request.distance.penetration && !request.all_depths && !request.per_pair;
  DistanceRequest dreq = request.distance;
  DistanceResult r;
  // An achieved distance or an overlap's (upper bound of) distance: no pair whose bound is above
  // it can be the closest.
  Scalar cull = kInf;
  const std::size_t np = pairs_.size();
  for (std::size_t step = 0; step < np && !result.early_exit; ++step) {
    const std::size_t pi = step == 0 ? first : (step <= first ? step - 1 : step);
    const ScenePair& p = pairs_[pi];
    Scalar need = kInf;
    if (!request.per_pair) need = std::max(cull, p.d_high);
    need = std::min(need, request.skip_beyond);
    Scalar lower = lower_[pi];
    if (lower >= need) {
      ++result.sphere_culled;
      continue;
    }
    const std::size_t a = p.body_a, b = p.body_b;
    for (std::size_t x : {a, b}) {
      if (!obb_ready_[x]) {
        obb_world_[x] = transform(T_world_body_[x], bodies_[x].bounds.obb);
        obb_ready_[x] = true;
      }
    }
    lower = std::max(lower, obb_distance_lower_bound(obb_world_[a], obb_world_[b]));
    if (lower >= need) {
      ++result.box_culled;
      result.pairs[pi].distance = lower;
      continue;
    }
    dreq.threshold = need;
    dreq.penetration = !defer;
    distance(bodies_[a].shape, T_world_body_[a], bodies_[b].shape, T_world_body_[b], dreq, r,
             &caches_[pi]);
    ++result.exact_queries;
    if (defer && r.status == DistanceStatus::Touching) {
      // Touching cores may still hide a depth only EPA finds: ask again with it.
      dreq.penetration = true;
      distance(bodies_[a].shape, T_world_body_[a], bodies_[b].shape, T_world_body_[b], dreq, r,
               &caches_[pi]);
      ++result.exact_queries;
    }
    if (defer && r.status == DistanceStatus::Overlap) {
      // Collision proven; minus an upper bound of the depth stands until EPA is needed.
      result.collision = true;
      (void)result.under_low.push_back(static_cast<std::uint16_t>(pi));
      (void)overlaps_.push_back(static_cast<std::uint16_t>(pi));
      result.pairs[pi] =
          PairDistance{std::min(-depth_bound(pi), r.distance), DistanceStatus::Overlap, false};
      cull = std::min(cull, r.distance);
      if (std::isfinite(request.stop_below)) result.early_exit = true;
      continue;
    }
    take(pi, r, false, request, result);
    cull = std::min(cull, result.min_distance);
  }
}

void Scene::deepest_overlaps(const ClearanceRequest& request, ClearanceResult& result) noexcept {
  DistanceRequest dreq = request.distance;
  dreq.threshold = std::numeric_limits<Scalar>::infinity();
  DistanceResult r;
  bool cleared = false;  // an overlap of GJK that EPA found only touching
  while (!overlaps_.empty()) {
    // The pair with the largest depth bound next (the most negative distance bound).
    std::size_t at = 0;
    for (std::size_t k = 1; k < overlaps_.size(); ++k) {
      if (result.pairs[overlaps_[k]].distance < result.pairs[overlaps_[at]].distance) at = k;
    }
    const std::size_t pi = overlaps_[at];
    const Scalar lower = result.pairs[pi].distance;
    // Stop once no bound left can beat the minimum (a tie replaces a closest that is no collision).
    if (result.closest_pair >= 0 &&
        (lower > result.min_distance ||
         (lower == result.min_distance && counts_as_collision(result.closest_status)))) {
      break;
    }
    overlaps_.erase(at);
    const SceneBody& a = bodies_[pairs_[pi].body_a];
    const SceneBody& b = bodies_[pairs_[pi].body_b];
    distance(a.shape, T_world_body_[pairs_[pi].body_a], b.shape, T_world_body_[pairs_[pi].body_b],
             dreq, r, &caches_[pi]);
    ++result.exact_queries;
    take(pi, r, true, request, result);
    cleared = cleared || !counts_as_collision(r.status);
  }
  overlaps_.clear();
  if (cleared) {
    result.collision = false;
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      result.collision = result.collision || counts_as_collision(result.pairs[k].status);
    }
  }
}

void Scene::take(std::size_t pi, const DistanceResult& r, bool listed,
                 const ClearanceRequest& request, ClearanceResult& result) const noexcept {
  // One exact pair result into the scene's: per pair, under d_low, the closest, early exit.
  const ScenePair& p = pairs_[pi];
  const bool failed = counts_as_collision(r.status);
  const Scalar d = failed ? std::min(r.distance, Scalar(0)) : r.distance;
  result.pairs[pi] = PairDistance{d, r.status, r.status != DistanceStatus::BeyondThreshold};
  if (failed) result.collision = true;
  const bool under = failed || d < p.d_low;
  if (under && !listed) (void)result.under_low.push_back(static_cast<std::uint16_t>(pi));
  if (!under && listed) {
    for (std::size_t k = 0; k < result.under_low.size(); ++k) {
      if (result.under_low[k] == pi) {
        result.under_low.erase(k);
        break;
      }
    }
  }
  const Scalar best = result.min_distance;
  if (d < best || (failed && result.closest_pair >= 0 &&
                   !counts_as_collision(result.closest_status) && d <= best)) {
    result.min_distance = d;
    result.min_exact = r.status != DistanceStatus::BeyondThreshold;
    result.closest_pair = static_cast<int>(pi);
    result.closest_status = r.status;
    result.point_a = r.point_a;
    result.point_b = r.point_b;
  }
  if (d < request.stop_below || (failed && std::isfinite(request.stop_below))) {
    result.early_exit = true;
  }
}

Scalar Scene::depth_bound(std::size_t pi) const noexcept {
  // Two directions: between the bounding spheres' centres, and the pair's last separating
  // direction (from its GJK cache; the robot moves little between queries).
  const std::size_t a = pairs_[pi].body_a, b = pairs_[pi].body_b;
  const auto along = [&](const Vec3& n) {
    return depth_upper_bound(bodies_[a].shape, T_world_body_[a], bodies_[b].shape, T_world_body_[b],
                             n);
  };
  Scalar bound = std::numeric_limits<Scalar>::infinity();
  const Vec3 centres = sphere_world_[b] - sphere_world_[a];
  if (centres.squaredNorm() > 0.0) bound = along(centres.normalized());
  const GjkCache& c = caches_[pi];
  if (c.valid && c.v.squaredNorm() > 0.0) {
    const Vec3 n = -(T_world_body_[a].linear() * c.v).normalized();
    if (n.allFinite()) bound = std::min(bound, along(n));
  }
  return bound;
}

}  // namespace vigil::geometry
