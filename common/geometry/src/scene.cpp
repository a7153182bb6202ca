// Scene construction from a cell and the clearance query (sphere, box, exact).
#include "vigil/geometry/scene.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::geometry {

namespace {

using GE = GeometryResultError;

Result<ConvexShape, GE> make_shape(const cell::ShapeSpec& s, Scalar margin) {
  switch (s.kind) {
    case cell::ShapeKind::Sphere:
      return ConvexShape::sphere(s.radius, margin);
    case cell::ShapeKind::Box:
      return ConvexShape::box(s.size, margin);
    case cell::ShapeKind::Cylinder:
      return ConvexShape::cylinder(s.radius, s.length, margin);
    case cell::ShapeKind::Mesh:
      return ConvexShape::from_mesh_file(s.mesh_file, s.mesh_scale, margin);
  }
  return GE{GeometryError::InvalidShape, "unknown shape kind"};
}

bool valid_thresholds(Scalar lo, Scalar hi) {
  return std::isfinite(lo) && std::isfinite(hi) && lo <= hi;
}

}  // namespace

Result<Scene, GE> Scene::from_cell(const cell::CellModel& cell, const SceneOptions& options) {
  Scene scene;
  scene.options_ = options;
  scene.tree_ = cell.tree;
  const std::size_t links = std::max(cell.links.size(), cell.tree.link_count);
  if (links > kMaxLinks) {
    return GE{GeometryError::BadLink,
              "cell has " + std::to_string(links) + " links, limit " + std::to_string(kMaxLinks)};
  }
  scene.link_names_.resize(links);
  for (std::size_t i = 0; i < cell.links.size(); ++i) scene.link_names_[i] = cell.links[i].name;

  // Rigid groups: follow fixed joints towards the root. Bodies of one group never move
  // relative to each other; group 0 is the world.
  std::vector<int> parent(links, -1);
  std::vector<bool> fixed_joint(links, true);
  for (const auto& j : cell.tree.joints) {
    if (j.child_link < 0 || static_cast<std::size_t>(j.child_link) >= links) continue;
    parent[static_cast<std::size_t>(j.child_link)] = j.parent_link;
    fixed_joint[static_cast<std::size_t>(j.child_link)] = j.type == kinematics::JointType::Fixed;
  }
  std::vector<int> root(links, 0);
  for (std::size_t i = 0; i < links; ++i) {
    int l = static_cast<int>(i);
    for (std::size_t guard = 0; guard <= links && l > 0; ++guard) {
      if (!fixed_joint[static_cast<std::size_t>(l)] || parent[static_cast<std::size_t>(l)] < 0)
        break;
      l = parent[static_cast<std::size_t>(l)];
    }
    root[i] = std::max(l, 0);
  }

  for (std::size_t li = 0; li < cell.links.size(); ++li) {
    const auto& link = cell.links[li];
    for (std::size_t k = 0; k < link.collision.size(); ++k) {
      const auto& spec = link.collision[k];
      const std::string name =
          link.name + "/" + (spec.name.empty() ? std::to_string(k) : spec.name);
      auto shape = make_shape(spec, options.margin);
      if (!shape) return GE{shape.error().code, "link '" + name + "': " + shape.error().message};
      if (!shape->valid()) {
        return GE{GeometryError::InvalidShape, "link '" + name + "': invalid " +
                                                   std::string(to_string(shape->kind())) +
                                                   " dimensions"};
      }
      auto b = scene.add_body(name, static_cast<int>(li), std::move(*shape), spec.T_link_shape,
                              root[li] != 0);
      if (!b) return b.error();
    }
  }
  for (std::size_t i = 0; i < scene.bodies_.size(); ++i) {
    for (std::size_t j = i + 1; j < scene.bodies_.size(); ++j) {
      const int la = scene.bodies_[i].link, lb = scene.bodies_[j].link;
      const int ra = root[static_cast<std::size_t>(la)], rb = root[static_cast<std::size_t>(lb)];
      if (ra == rb) continue;
      // Parent/child links (MoveIt's "Adjacent") and the SRDF list, from the model's data.
      const bool adjacent =
          parent[static_cast<std::size_t>(la)] == lb || parent[static_cast<std::size_t>(lb)] == la;
      if (adjacent) continue;
      const bool disabled =
          std::any_of(cell.disabled_pairs.begin(), cell.disabled_pairs.end(), [&](const auto& d) {
            return (d.first == la && d.second == lb) || (d.first == lb && d.second == la);
          });
      if (disabled) continue;
      auto p = scene.add_pair(static_cast<int>(i), static_cast<int>(j));
      if (!p) return p.error();
    }
  }
  return scene;
}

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
    return GE{GeometryError::InvalidShape, "pair '" + pair_name(pair) + "': need d_low <= d_high"};
  }
  pairs_[static_cast<std::size_t>(pair)].d_low = d_low;
  pairs_[static_cast<std::size_t>(pair)].d_high = d_high;
  return {};
}

Status<GE> Scene::set_link_pair_thresholds(const std::string& link_a, const std::string& link_b,
                                           Scalar d_low, Scalar d_high) {
  if (!valid_thresholds(d_low, d_high)) {
    return GE{GeometryError::InvalidShape,
              "links '" + link_a + "'/'" + link_b + "': need d_low <= d_high"};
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

void Scene::clearance_at(const kinematics::LinkPoses& T_world_link, const ClearanceRequest& request,
                         ClearanceResult& result) noexcept {
  constexpr Scalar kInf = std::numeric_limits<Scalar>::infinity();
  result.min_distance = kInf;
  result.min_exact = false;
  result.closest_pair = -1;
  result.closest_status = DistanceStatus::NotRun;
  result.point_a = result.point_b = Vec3::Zero();
  result.collision = false;
  result.early_exit = false;
  result.under_low.clear();
  result.exact_queries = result.sphere_culled = result.box_culled = 0;
  const std::size_t nb = bodies_.size();
  const std::size_t np = pairs_.size();
  if (np == 0) return;

  const auto place = [&](std::size_t i) {
    const SceneBody& b = bodies_[i];
    T_world_body_[i] = T_world_link[static_cast<std::size_t>(b.link)] * b.T_link_body;
    sphere_world_[i] = T_world_body_[i] * b.bounds.sphere.centre;
  };
  for (std::size_t i = 0; i < nb; ++i) {
    if (bodies_[i].moving) place(i);
    obb_ready_[i] = false;
  }
  // World-fixed bodies: placed again only where their link's pose differs (exactly) from the
  // one they were placed at, so the result is the same as placing them every query.
  std::array<std::int8_t, kMaxLinks> moved;  // per link: -1 not compared yet, 0 same, 1 moved
  moved.fill(-1);
  for (const std::uint16_t i : static_bodies_) {
    const auto l = static_cast<std::size_t>(bodies_[i].link);
    if (moved[l] < 0) {
      moved[l] =
          !static_link_placed_[l] || !(static_link_pose_[l].matrix() == T_world_link[l].matrix());
      static_link_pose_[l] = T_world_link[l];
      static_link_placed_[l] = true;
    }
    if (moved[l] > 0) place(i);
  }
  // Sphere pretest for every pair. The pair with the smallest bound goes first, so the running
  // minimum culls the others from the start; the rest follow in list order (a sort costs more
  // than it saves: pairs below d_high are computed whatever the order). The smallest bound is
  // kept in a register and the radii come packed: this loop is what grows with the pairs.
  std::size_t first = 0;
  Scalar first_lower = kInf;
  for (std::size_t k = 0; k < np; ++k) {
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

  Scalar best = kInf;
  DistanceRequest dreq = request.distance;
  DistanceResult r;
  for (std::size_t step = 0; step < np; ++step) {
    const std::size_t pi = step == 0 ? first : (step <= first ? step - 1 : step);
    const ScenePair& p = pairs_[pi];
    Scalar need = request.per_pair ? kInf : std::max(best, p.d_high);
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
    distance(bodies_[a].shape, T_world_body_[a], bodies_[b].shape, T_world_body_[b], dreq, r,
             &caches_[pi]);
    ++result.exact_queries;
    const bool failed = counts_as_collision(r.status);
    const Scalar d = failed ? std::min(r.distance, Scalar(0)) : r.distance;
    result.pairs[pi] = PairDistance{d, r.status, r.status != DistanceStatus::BeyondThreshold};
    if (failed) result.collision = true;
    if (failed || d < p.d_low) (void)result.under_low.push_back(static_cast<std::uint16_t>(pi));
    if (d < best || (failed && result.closest_pair >= 0 &&
                     !counts_as_collision(result.closest_status) && d <= best)) {
      best = d;
      result.min_distance = d;
      result.min_exact = r.status != DistanceStatus::BeyondThreshold;
      result.closest_pair = static_cast<int>(pi);
      result.closest_status = r.status;
      result.point_a = r.point_a;
      result.point_b = r.point_b;
    }
    if (d < request.stop_below || (failed && std::isfinite(request.stop_below))) {
      result.early_exit = true;
      break;
    }
  }
  if (result.closest_pair < 0) {
    // Everything culled: the smallest bound stands for the minimum.
    const std::size_t pi = first;
    result.closest_pair = static_cast<int>(pi);
    result.min_distance = result.pairs[pi].distance;
    result.min_exact = false;
  }
}

}  // namespace vigil::geometry
