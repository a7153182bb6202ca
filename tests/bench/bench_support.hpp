// Shared by the geometry benchmarks: per-query timing counters and FCL's whole-scene clearance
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
#include <random>
#include <string>
#include <vector>

#include <fcl/fcl.h>

#include "fcl_oracle.hpp"
#include "vigil/geometry/scene.hpp"

namespace vigil::bench {

using Clock = std::chrono::steady_clock;

// Per-query timing -> median / p99 / mean counters (wall clock). Scene benchmarks also time
// each query in thread CPU time (cpu_*_us): on a shared machine preemption inflates the wall
// clock's tail, the CPU clock shows the work itself.
inline double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

class Timings {
 public:
  explicit Timings(std::size_t n) { t_.reserve(n); }
  void add(Clock::duration d) { t_.push_back(std::chrono::duration<double, std::micro>(d).count()); }
  void add_cpu(double us) { cpu_.push_back(us); }
  void report(benchmark::State& state) {
    put(state, t_, "");
    put(state, cpu_, "cpu_");
  }

 private:
  static void put(benchmark::State& state, std::vector<double> s, const std::string& prefix) {
    if (s.empty()) return;
    std::sort(s.begin(), s.end());
    const auto at = [&](double q) {
      return s[std::min(s.size() - 1, static_cast<std::size_t>(q * static_cast<double>(s.size())))];
    };
    double sum = 0;
    for (double x : s) sum += x;
    state.counters[prefix + "median_us"] = at(0.5);
    state.counters[prefix + "p99_us"] = at(0.99);
    state.counters[prefix + "mean_us"] = sum / static_cast<double>(s.size());
    state.counters[prefix + "max_us"] = s.back();
    if (prefix.empty()) state.counters["queries"] = static_cast<double>(s.size());
  }
  std::vector<double> t_, cpu_;
};

/// n joint configurations drawn uniformly within the tree's joint limits (+-pi where unlimited).
inline std::vector<JointArray> random_configurations(const kinematics::Tree& tree, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<JointArray> out;
  for (int i = 0; i < n; ++i) {
    JointArray q{};
    for (const auto& j : tree.joints) {
      if (j.q_index < 0) continue;
      const Scalar lo = std::isfinite(j.lower) ? j.lower : -kPi;
      const Scalar hi = std::isfinite(j.upper) ? j.upper : kPi;
      q[static_cast<std::size_t>(j.q_index)] = std::uniform_real_distribution<Scalar>(lo, hi)(rng);
    }
    out.push_back(q);
  }
  return out;
}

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

inline bool fcl_distance_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data, double& dist) {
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
  for (const auto& p : scene.pairs()) fs->allowed[p.body_a][p.body_b] = fs->allowed[p.body_b][p.body_a] = 1;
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
    fs.objects[k]->setTransform(geometry::oracle::to_fcl(P[static_cast<std::size_t>(b.link)] * b.T_link_body));
    fs.objects[k]->computeAABB();
  }
  fs.manager.update();
  fs.min_distance = std::numeric_limits<double>::max();
  fs.distance_calls = 0;
  fs.manager.distance(&fs, fcl_distance_callback);
  return fs.min_distance;
}

}  // namespace vigil::bench
