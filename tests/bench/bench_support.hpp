// Shared by the geometry benchmarks (timing counters: bench_clock.hpp): FCL's whole-scene clearance
// over the same bodies and pairs as a vigil Scene (the peer, side by side in one run).
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fcl/fcl.h>

#include "bench_clock.hpp"
#include "fcl_oracle.hpp"
#include "scale_cell.hpp"
#include "vigil/geometry/scene.hpp"

namespace vigil::bench {

// FCL: every body a CollisionObject (hull bodies as fcl::Convex), a DynamicAABBTree manager,
// moving objects re-posed and the tree updated per query, then manager->distance() whose
// callback computes fcl::distance only for the scene's own pair list.
struct FclScene {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<std::vector<char>> allowed;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  fcl::GJKSolverType solver = fcl::GST_LIBCCD;
  double min_distance = 0;
  int distance_calls = 0;
};

inline bool fcl_distance_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data,
                                  double& dist) {
  auto* s = static_cast<FclScene*>(data);
  const auto a = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(o1->getUserData()));
  const auto b = static_cast<std::size_t>(reinterpret_cast<std::intptr_t>(o2->getUserData()));
  if (!s->allowed[a][b]) return false;
  fcl::DistanceRequestd req;
  req.gjk_solver_type = s->solver;
  fcl::DistanceResultd res;
  fcl::distance(o1, o2, req, res);
  ++s->distance_calls;
  if (res.min_distance < s->min_distance) s->min_distance = res.min_distance;
  dist = s->min_distance;
  return dist <= 0;
}

/// The scene's bodies and pairs in FCL, posed at q0 (the static ones stay there).
inline std::unique_ptr<FclScene> make_fcl_scene(const geometry::Scene& scene, const JointArray& q0,
                                                fcl::GJKSolverType solver) {
  auto fs = std::make_unique<FclScene>();
  fs->solver = solver;
  const std::size_t nb = scene.body_count();
  fs->allowed.assign(nb, std::vector<char>(nb, 0));
  for (const auto& p : scene.pairs())
    fs->allowed[p.body_a][p.body_b] = fs->allowed[p.body_b][p.body_a] = 1;
  kinematics::LinkPoses P;
  scene.tree().forward(q0, P);
  std::vector<fcl::CollisionObjectd*> raw;
  for (std::size_t i = 0; i < nb; ++i) {
    const auto& b = scene.body(static_cast<int>(i));
    auto o = std::make_unique<fcl::CollisionObjectd>(
        geometry::oracle::to_fcl(b.shape),
        geometry::oracle::to_fcl(P[static_cast<std::size_t>(b.link)] * b.T_link_body));
    o->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    o->computeAABB();
    raw.push_back(o.get());
    fs->objects.push_back(std::move(o));
  }
  fs->manager.registerObjects(raw);
  fs->manager.setup();
  return fs;
}

/// One whole-scene clearance in FCL at q (forward kinematics included, like Scene::clearance).
inline double fcl_scene_clearance(FclScene& fs, const geometry::Scene& scene, const JointArray& q,
                                  kinematics::LinkPoses& P) {
  scene.tree().forward(q, P);
  for (std::size_t k = 0; k < fs.objects.size(); ++k) {
    const auto& b = scene.body(static_cast<int>(k));
    if (!b.moving) continue;
    fs.objects[k]->setTransform(
        geometry::oracle::to_fcl(P[static_cast<std::size_t>(b.link)] * b.T_link_body));
    fs.objects[k]->computeAABB();
  }
  fs.manager.update();
  fs.min_distance = std::numeric_limits<double>::max();
  fs.distance_calls = 0;
  fs.manager.distance(&fs, fcl_distance_callback);
  return fs.min_distance;
}

/// Wall-clock p99 per class of configuration (in collision or clear, by our default request),
/// so a tail can be told apart: colliding configurations are where the default request computes
/// depths and FCL's callback stops at the first contact (counters clear_p99_us, collision_p99_us,
/// collision_fraction). classes: one flag per configuration of qs, or null (no split).
class ClassTimings {
 public:
  explicit ClassTimings(const std::vector<char>* classes) : classes_(classes) {}
  /// One query's time and its exact pair queries (ours) or fcl::distance calls (FCL).
  void add(std::size_t config, Clock::duration d, double exact) {
    if (classes_ == nullptr || classes_->empty()) return;
    const double us = std::chrono::duration<double, std::micro>(d).count();
    const bool hit = (*classes_)[config % classes_->size()] != 0;
    (hit ? hit_ : clear_).push_back(us);
    (hit ? hit_exact_ : clear_exact_) += exact;
  }
  void report(benchmark::State& state) {
    if (classes_ == nullptr || classes_->empty()) return;
    const auto n = static_cast<double>(hit_.size() + clear_.size());
    state.counters["collision_fraction"] = n > 0 ? static_cast<double>(hit_.size()) / n : 0.0;
    state.counters["clear_median_us"] = quantile(clear_, 0.5);
    state.counters["clear_p99_us"] = quantile(clear_, 0.99);
    state.counters["collision_median_us"] = quantile(hit_, 0.5);
    state.counters["collision_p99_us"] = quantile(hit_, 0.99);
    const auto per = [](double sum, const std::vector<double>& v) {
      return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
    };
    state.counters["clear_exact_per_query"] = per(clear_exact_, clear_);
    state.counters["collision_exact_per_query"] = per(hit_exact_, hit_);
  }

 private:
  const std::vector<char>* classes_;
  std::vector<double> clear_, hit_;
  double clear_exact_ = 0, hit_exact_ = 0;
};

/// Whether our default request finds each configuration of qs in collision (for ClassTimings).
inline std::vector<char> collision_classes(geometry::Scene& scene,
                                           const std::vector<JointArray>& qs) {
  auto res = std::make_unique<geometry::ClearanceResult>();
  std::vector<char> c;
  c.reserve(qs.size());
  for (const auto& q : qs) {
    scene.clearance(q, geometry::ClearanceRequest{}, *res);
    c.push_back(res->collision ? 1 : 0);
  }
  scene.reset_warm_starts();
  return c;
}

/// Whole-scene clearance, ours (the default request unless given), timed per query over qs in turn.
inline void bench_scene_ours(benchmark::State& state, geometry::Scene& scene,
                             const std::vector<JointArray>& qs,
                             const geometry::ClearanceRequest& req = {},
                             const std::vector<char>* classes = nullptr) {
  auto res = std::make_unique<geometry::ClearanceResult>();
  scene.reset_warm_starts();
  Timings t(1 << 20);
  ClassTimings ct(classes);
  std::size_t i = 0;
  double exact = 0, after_sphere = 0;
  for (auto _ : state) {
    const double c0 = thread_cpu_us();
    const auto t0 = Clock::now();
    scene.clearance(qs[i % qs.size()], req, *res);
    const auto dt = Clock::now() - t0;
    t.add(dt);
    ct.add(i++, dt, res->exact_queries);
    t.add_cpu(thread_cpu_us() - c0);
    exact += res->exact_queries;
    after_sphere += static_cast<double>(scene.pair_count()) - res->sphere_culled;
    benchmark::DoNotOptimize(res->min_distance);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["bodies"] = static_cast<double>(scene.body_count());
  state.counters["pairs"] = static_cast<double>(scene.pair_count());
  state.counters["configs"] = static_cast<double>(qs.size());
  state.counters["pairs_after_sphere"] = after_sphere / n;
  state.counters["exact_pairs_per_query"] = exact / n;
  t.report(state);
  ct.report(state);
}

/// The same in FCL (make_fcl_scene, fcl_scene_clearance); exact_pairs_per_query counts its
/// fcl::distance calls.
inline void bench_scene_fcl(benchmark::State& state, const geometry::Scene& scene,
                            const std::vector<JointArray>& qs, fcl::GJKSolverType solver,
                            const std::vector<char>* classes = nullptr) {
  auto fs = make_fcl_scene(scene, qs.front(), solver);
  kinematics::LinkPoses P;
  Timings t(1 << 20);
  ClassTimings ct(classes);
  std::size_t i = 0;
  double calls = 0;
  for (auto _ : state) {
    const double c0 = thread_cpu_us();
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(fcl_scene_clearance(*fs, scene, qs[i % qs.size()], P));
    const auto dt = Clock::now() - t0;
    t.add(dt);
    ct.add(i++, dt, fs->distance_calls);
    t.add_cpu(thread_cpu_us() - c0);
    calls += fs->distance_calls;
  }
  state.counters["bodies"] = static_cast<double>(scene.body_count());
  state.counters["pairs"] = static_cast<double>(scene.pair_count());
  state.counters["exact_pairs_per_query"] = calls / static_cast<double>(state.iterations());
  t.report(state);
  ct.report(state);
}

}  // namespace vigil::bench
