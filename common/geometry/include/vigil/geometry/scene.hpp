// Scene clearance: all collision pairs of a cell, culled by sphere and box, exact by GJK.
//
// Usage (the watchdog, the planner and the emulator's ground truth do this):
//
//   auto cell = vigil::cell::load_cell(vigil::cell::reference_cell_dir());
//   auto scene = vigil::cell::scene_from_cell(*cell);             // once, at init (heap here)
//   if (!scene) { /* scene.error().message names the link / mesh */ }
//   scene->set_link_pair_thresholds("probe", "table_top", 0.020, 0.050);  // d_low, d_high, m
//   vigil::geometry::ClearanceRequest req;                         // defaults: min + d_low pairs
//   vigil::geometry::ClearanceResult res;                          // reuse: fixed memory
//   scene->clearance(q, req, res);                                 // q: JointArray, rad; no heap
//   if (res.collision || res.min_distance < 0.01) { ... }
//   // res.closest_pair, res.point_a/point_b (world), res.under_low (pair indices),
//   // res.pairs[i].distance (exact when .exact; else a lower bound), scene->pair(i).d_low ...
//   // Swept checks: scene->clearance_at(link_poses, req, res) with your own LinkPoses, and
//   // scene->body(i).link / .sphere_link (centre in the link frame, radius) per body.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vigil/core/fixed_vector.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/geometry/bounds.hpp"
#include "vigil/geometry/distance.hpp"
#include "vigil/geometry/shape.hpp"
#include "vigil/kinematics/tree.hpp"

namespace vigil::geometry {

/// One convex collision body, rigidly attached to a link of the tree.
struct SceneBody {
  std::string name;     ///< "<link>/<element name or index>"
  int link = 0;         ///< tree link index (0 = world)
  bool moving = false;  ///< false when rigidly fixed to the world
  ConvexShape shape;
  Iso3 T_link_body = Iso3::Identity();
  ShapeBounds bounds;          ///< in the body frame
  BoundingSphere sphere_link;  ///< bounding sphere, centre in the LINK frame; m
};

/// A pair the scene tests, with the paper's thresholds.
struct ScenePair {
  std::uint16_t body_a = 0, body_b = 0;
  std::int16_t link_a = 0, link_b = 0;
  Scalar d_low = 0.010;   ///< m: below this the constraint is violated
  Scalar d_high = 0.050;  ///< m: above this the constraint is fully satisfied
};

/// Per-pair outcome of a scene query.
struct PairDistance {
  Scalar distance = std::numeric_limits<Scalar>::infinity();  ///< m; a lower bound if !exact
  DistanceStatus status = DistanceStatus::NotRun;
  bool exact = false;  ///< true when computed by GJK/MPR to tolerance
};

struct ClearanceRequest {
  /// Compute every pair exactly (up to skip_beyond); otherwise a pair is exact when it is the
  /// closest or below its d_high, and a proven lower bound else.
  bool per_pair = false;
  /// Pairs whose bounding volumes are farther apart than this (m) are not computed exactly.
  Scalar skip_beyond = std::numeric_limits<Scalar>::infinity();
  /// Threshold query: stop as soon as a pair is closer than this (m); -inf disables.
  Scalar stop_below = -std::numeric_limits<Scalar>::infinity();
  /// Compute the EPA depth of every overlapping pair. By default only the pairs that can be the
  /// deepest get one (the minimum stays exact); the other overlapping pairs keep status Overlap,
  /// exact = false and minus an upper bound of their depth (a lower bound of the distance).
  bool all_depths = false;
  DistanceRequest distance;  ///< GJK/MPR settings (threshold is set per pair by the scene)
};

struct ClearanceResult {
  Scalar min_distance = std::numeric_limits<Scalar>::infinity();  ///< m, signed
  bool min_exact = false;  ///< false when every pair was culled (then a lower bound)
  int closest_pair = -1;   ///< index into Scene::pairs()
  DistanceStatus closest_status = DistanceStatus::NotRun;
  Vec3 point_a = Vec3::Zero();  ///< witness on the closest pair's body_a, world; m
  Vec3 point_b = Vec3::Zero();  ///< witness on body_b, world; m
  bool collision = false;       ///< some pair overlaps or failed (fail safe)
  bool early_exit = false;      ///< stopped by stop_below
  FixedVector<std::uint16_t, kMaxPairs> under_low;  ///< pairs with distance < d_low or failed
  std::array<PairDistance, kMaxPairs> pairs{};      ///< indexed like Scene::pairs()
  int exact_queries = 0, sphere_culled = 0, box_culled = 0;  ///< work done
};

struct SceneOptions {
  Scalar default_d_low = 0.010;   ///< m
  Scalar default_d_high = 0.050;  ///< m
  Scalar margin = 0.0;            ///< protective margin added to every body; m
};

/// Scene of bodies and pairs. Built once (heap); queries are noexcept, allocation-free and
/// bounded, and reuse per-pair warm starts. One Scene per thread (queries mutate caches).
class Scene {
 public:
  Scene() = default;
  /// New pairs take their thresholds from the options (a cell's scene: cell::scene_from_cell).
  explicit Scene(const SceneOptions& options) : options_(options) {}

  // Construction (cell::scene_from_cell, tests, tools). add_pair after all bodies.
  void set_tree(const kinematics::Tree& tree) { tree_ = tree; }
  /// Link names by link index (pair names and set_link_pair_thresholds use them).
  void set_link_names(std::vector<std::string> names) { link_names_ = std::move(names); }
  [[nodiscard]] const SceneOptions& options() const noexcept { return options_; }
  Result<int, GeometryResultError> add_body(std::string name, int link, ConvexShape shape,
                                            const Iso3& T_link_body = Iso3::Identity(),
                                            bool moving = true);
  Result<int, GeometryResultError> add_pair(int body_a, int body_b);
  /// Adds every pair of bodies on different links whose link pair `keep(link_a, link_b)` is true.
  template <typename Keep>
  Status<GeometryResultError> add_pairs_if(Keep keep);

  // Thresholds (the watchdog / planner set them from YAML).
  Status<GeometryResultError> set_pair_thresholds(int pair, Scalar d_low, Scalar d_high);
  /// All pairs between two links (by name, either order). Error when no pair matches.
  Status<GeometryResultError> set_link_pair_thresholds(const std::string& link_a,
                                                       const std::string& link_b, Scalar d_low,
                                                       Scalar d_high);
  void set_all_thresholds(Scalar d_low, Scalar d_high) noexcept;

  /// Clearance at joint values q (rad), via the tree's forward kinematics.
  void clearance(const JointArray& q, const ClearanceRequest& request,
                 ClearanceResult& result) noexcept;
  /// Clearance at given link poses (world frame), e.g. swept or predicted poses.
  void clearance_at(const kinematics::LinkPoses& T_world_link, const ClearanceRequest& request,
                    ClearanceResult& result) noexcept;
  /// Exact distance of one pair at link poses (warm-started).
  void pair_distance(int pair, const kinematics::LinkPoses& T_world_link,
                     const DistanceRequest& request, DistanceResult& result) noexcept;

  void reset_warm_starts() noexcept;

  [[nodiscard]] std::size_t body_count() const noexcept { return bodies_.size(); }
  [[nodiscard]] std::size_t pair_count() const noexcept { return pairs_.size(); }
  [[nodiscard]] const SceneBody& body(int i) const {
    return bodies_.at(static_cast<std::size_t>(i));
  }
  [[nodiscard]] const ScenePair& pair(int i) const {
    return pairs_.at(static_cast<std::size_t>(i));
  }
  [[nodiscard]] const std::vector<SceneBody>& bodies() const noexcept { return bodies_; }
  [[nodiscard]] const std::vector<ScenePair>& pairs() const noexcept { return pairs_; }
  /// Pair index of two bodies (either order), -1 when not in the scene.
  [[nodiscard]] int find_pair(int body_a, int body_b) const noexcept;
  [[nodiscard]] std::string pair_name(int pair) const;
  [[nodiscard]] const kinematics::Tree& tree() const noexcept { return tree_; }
  [[nodiscard]] const std::vector<std::string>& link_names() const noexcept { return link_names_; }

 private:
  kinematics::Tree tree_;
  std::vector<std::string> link_names_;
  std::vector<SceneBody> bodies_;
  std::vector<ScenePair> pairs_;
  std::vector<GjkCache> caches_;
  SceneOptions options_;
  // Scratch, sized at build time (no heap in queries).
  kinematics::LinkPoses poses_{};
  std::array<Iso3, kMaxBodies> T_world_body_{};
  std::array<Vec3, kMaxBodies> sphere_world_{};
  // Broadphase data (docs/geometry.md, "Scale"): bounding-sphere radii packed for the pair loop;
  // world-fixed bodies are re-placed only when their link's pose changes (it never does for
  // clearance(q)), so a cell of many fixtures costs per query what its moving bodies cost.
  std::array<Scalar, kMaxBodies> sphere_radius_{};
  FixedVector<std::uint16_t, kMaxBodies> static_bodies_;  ///< bodies with moving == false
  std::array<Iso3, kMaxLinks> static_link_pose_{};        ///< link pose they were placed at
  std::array<bool, kMaxLinks> static_link_placed_{};      ///< ... valid (false: place again)
  std::array<Obb, kMaxBodies> obb_world_{};
  std::array<bool, kMaxBodies> obb_ready_{};
  std::array<Scalar, kMaxPairs> lower_{};           ///< sphere bound per pair
  FixedVector<std::uint16_t, kMaxPairs> overlaps_;  ///< overlapping pairs, depth not yet computed

  // The steps of clearance_at (scene.cpp).
  void place_bodies(const kinematics::LinkPoses& T_world_link) noexcept;
  std::size_t sphere_bounds(ClearanceResult& result) noexcept;
  void exact_pass(const ClearanceRequest& request, std::size_t first,
                  ClearanceResult& result) noexcept;
  void deepest_overlaps(const ClearanceRequest& request, ClearanceResult& result) noexcept;
  void take(std::size_t pi, const DistanceResult& r, bool listed, const ClearanceRequest& request,
            ClearanceResult& result) const noexcept;
  [[nodiscard]] Scalar depth_bound(std::size_t pi) const noexcept;
};

template <typename Keep>
Status<GeometryResultError> Scene::add_pairs_if(Keep keep) {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    for (std::size_t j = i + 1; j < bodies_.size(); ++j) {
      if (bodies_[i].link == bodies_[j].link) continue;
      if (!bodies_[i].moving && !bodies_[j].moving) continue;
      if (!keep(bodies_[i].link, bodies_[j].link)) continue;
      auto r = add_pair(static_cast<int>(i), static_cast<int>(j));
      if (!r) return r.error();
    }
  }
  return {};
}

}  // namespace vigil::geometry
