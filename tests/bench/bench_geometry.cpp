// Geometry benchmarks, side by side with FCL and libccd in one run (Google Benchmark, JSON).
//
// pair_*:  one hull pair (100 / 500 / 1500 vertices), random relative poses.
// scene_*: the whole reference cell, all pairs, at random joint configurations (and along a
//          smooth trajectory); ours vs FCL's DynamicAABBTree manager + distance on the SAME
//          pairs and the SAME geometry (hulls as fcl::Convex).
// Each benchmark times every query and reports median_us / p99_us / mean_us counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <ccd/ccd.h>
#include <fcl/fcl.h>

#include "bench_support.hpp"
#include "fcl_oracle.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/geometry/distance.hpp"
#include "vigil/geometry/scene.hpp"

namespace {

using namespace vigil;
using namespace vigil::geometry;
using bench::Clock;
using bench::thread_cpu_us;
using bench::Timings;

// ---- Single pair ----

std::vector<Vec3> ellipsoid_points(std::mt19937_64& rng, int n, const Vec3& axes) {
  std::normal_distribution<Scalar> g(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    Vec3 d(g(rng), g(rng), g(rng));
    pts.push_back(d.normalized().cwiseProduct(axes));
  }
  return pts;
}

struct PairFixture {
  ConvexShape a, b;
  std::shared_ptr<fcl::CollisionGeometryd> fa, fb;
  std::vector<Iso3> poses;   // B relative to A (A at identity), random
  std::vector<Iso3> smooth;  // B along a smooth path (warm-start case)
};

const PairFixture& pair_fixture(int n) {
  static std::map<int, PairFixture> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  std::mt19937_64 rng(1000 + static_cast<unsigned>(n));
  PairFixture f;
  f.a = *ConvexShape::hull(ellipsoid_points(rng, n, Vec3(0.25, 0.18, 0.12)));
  f.b = *ConvexShape::hull(ellipsoid_points(rng, n, Vec3(0.2, 0.22, 0.15)));
  f.fa = oracle::to_fcl(f.a);
  f.fb = oracle::to_fcl(f.b);
  std::normal_distribution<Scalar> g(0.0, 1.0);
  std::uniform_real_distribution<Scalar> r(0.45, 0.8);
  for (int i = 0; i < 4096; ++i) {
    Quat q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    Iso3 T = Iso3::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = Vec3(g(rng), g(rng), g(rng)).normalized() * r(rng);
    f.poses.push_back(T);
  }
  for (int i = 0; i < 4096; ++i) {
    const Scalar s = 0.002 * i;
    Iso3 T = Iso3::Identity();
    T.linear() = (Eigen::AngleAxisd(s, Vec3(0.2, 0.9, 0.4).normalized())).toRotationMatrix();
    T.translation() = Vec3(0.55 * std::cos(s), 0.55 * std::sin(s), 0.1 * std::sin(3 * s));
    f.smooth.push_back(T);
  }
  return cache.emplace(n, std::move(f)).first->second;
}

void pair_ours(benchmark::State& state) {
  const auto& f = pair_fixture(static_cast<int>(state.range(0)));
  Timings t(1 << 20);
  std::size_t i = 0;
  DistanceRequest req;
  DistanceResult r;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    distance(f.a, Iso3::Identity(), f.b, f.poses[i++ % f.poses.size()], req, r, nullptr);
    t.add(Clock::now() - t0);
    benchmark::DoNotOptimize(r.distance);
  }
  state.counters["vertices"] = static_cast<double>(f.a.hull_data()->vertices.size());
  t.report(state);
}

void pair_ours_warm(benchmark::State& state) {
  const auto& f = pair_fixture(static_cast<int>(state.range(0)));
  Timings t(1 << 20);
  std::size_t i = 0;
  DistanceRequest req;
  DistanceResult r;
  GjkCache cache;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    distance(f.a, Iso3::Identity(), f.b, f.smooth[i++ % f.smooth.size()], req, r, &cache);
    t.add(Clock::now() - t0);
    benchmark::DoNotOptimize(r.distance);
  }
  t.report(state);
}

void pair_ours_boolean(benchmark::State& state) {
  const auto& f = pair_fixture(static_cast<int>(state.range(0)));
  Timings t(1 << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const bool hit = closer_than(f.a, Iso3::Identity(), f.b, f.poses[i++ % f.poses.size()], 0.0);
    t.add(Clock::now() - t0);
    benchmark::DoNotOptimize(hit);
  }
  t.report(state);
}

void pair_fcl(benchmark::State& state, fcl::GJKSolverType solver) {
  const auto& f = pair_fixture(static_cast<int>(state.range(0)));
  fcl::CollisionObjectd oa(f.fa), ob(f.fb);
  fcl::DistanceRequestd req;
  req.gjk_solver_type = solver;
  Timings t(1 << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    ob.setTransform(oracle::to_fcl(f.poses[i++ % f.poses.size()]));
    fcl::DistanceResultd res;
    fcl::distance(&oa, &ob, req, res);
    t.add(Clock::now() - t0);
    benchmark::DoNotOptimize(res.min_distance);
  }
  t.report(state);
}
void pair_fcl_libccd(benchmark::State& s) { pair_fcl(s, fcl::GST_LIBCCD); }
void pair_fcl_indep(benchmark::State& s) { pair_fcl(s, fcl::GST_INDEP); }

// libccd boolean GJK with the usual brute-force vertex support (world frame).
struct CcdHull {
  const std::vector<Vec3>* v;
  Iso3 T;
};
void ccd_hull_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* h = static_cast<const CcdHull*>(obj);
  const Vec3 d = h->T.linear().transpose() * Vec3(dir->v[0], dir->v[1], dir->v[2]);
  std::size_t best = 0;
  Scalar best_dot = (*h->v)[0].dot(d);
  for (std::size_t i = 1; i < h->v->size(); ++i) {
    const Scalar s = (*h->v)[i].dot(d);
    if (s > best_dot) {
      best_dot = s;
      best = i;
    }
  }
  const Vec3 p = h->T * (*h->v)[best];
  out->v[0] = p.x();
  out->v[1] = p.y();
  out->v[2] = p.z();
}

void pair_ccd_gjk_intersect(benchmark::State& state) {
  const auto& f = pair_fixture(static_cast<int>(state.range(0)));
  CcdHull ha{&f.a.hull_data()->vertices, Iso3::Identity()};
  CcdHull hb{&f.b.hull_data()->vertices, Iso3::Identity()};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd_hull_support;
  ccd.support2 = ccd_hull_support;
  ccd.max_iterations = 128;
  Timings t(1 << 20);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    hb.T = f.poses[i++ % f.poses.size()];
    const int hit = ccdGJKIntersect(&ha, &hb, &ccd);
    t.add(Clock::now() - t0);
    benchmark::DoNotOptimize(hit);
  }
  t.report(state);
}

BENCHMARK(pair_ours)->Arg(100)->Arg(500)->Arg(1500)->Iterations(20000);
BENCHMARK(pair_ours_warm)->Arg(100)->Arg(500)->Arg(1500)->Iterations(20000);
BENCHMARK(pair_ours_boolean)->Arg(100)->Arg(500)->Arg(1500)->Iterations(20000);
BENCHMARK(pair_fcl_libccd)->Arg(100)->Arg(500)->Arg(1500)->Iterations(20000);
BENCHMARK(pair_fcl_indep)->Arg(100)->Arg(500)->Arg(1500)->Iterations(20000);
BENCHMARK(pair_ccd_gjk_intersect)->Arg(100)->Arg(500)->Arg(1500)->Iterations(20000);

// ---- Whole reference cell ----

struct SceneFixture {
  cell::CellModel cell;
  Scene scene;
  std::vector<JointArray> random_q, smooth_q;
  std::vector<char> random_in_collision;  ///< per random_q: our default request finds a collision
  bool ok = false;
};

SceneFixture& scene_fixture() {
  static SceneFixture f;
  static bool done = false;
  if (done) return f;
  done = true;
  auto c = cell::load_cell(cell::reference_cell_dir());
  if (!c) return f;
  f.cell = std::move(*c);
  auto s = cell::scene_from_cell(f.cell);
  if (!s) return f;
  f.scene = std::move(*s);
  f.random_q =
      scale::random_configurations(f.cell.tree, std::getenv("VIGIL_BENCH_QUICK") ? 512 : 4096, 7);
  // Smooth path between random configurations (about 1 degree per sample on the largest joint).
  for (std::size_t k = 0; k + 1 < std::min<std::size_t>(f.random_q.size(), 33); ++k) {
    const JointArray& a = f.random_q[k];
    const JointArray& b = f.random_q[k + 1];
    Scalar span = 0;
    for (std::size_t j = 0; j < a.size(); ++j) span = std::max(span, std::abs(b[j] - a[j]));
    const int steps = std::max(2, static_cast<int>(span / deg2rad(1.0)));
    for (int s = 0; s < steps; ++s) {
      JointArray q{};
      for (std::size_t j = 0; j < a.size(); ++j) q[j] = a[j] + (b[j] - a[j]) * s / steps;
      f.smooth_q.push_back(q);
    }
  }
  f.random_in_collision = bench::collision_classes(f.scene, f.random_q);
  f.ok = true;
  return f;
}

void scene_ours(benchmark::State& state, bool smooth, bool first_contact = false) {
  auto& f = scene_fixture();
  if (!f.ok) {
    state.SkipWithError("reference cell did not load");
    return;
  }
  ClearanceRequest req;
  if (first_contact) {
    // FCL's question: the minimum distance, stopping at the first pair found in contact (its
    // callback returns at dist <= 0), no penetration depth.
    req.stop_below = 0.0;
    req.distance.penetration = false;
  }
  bench::bench_scene_ours(state, f.scene, smooth ? f.smooth_q : f.random_q, req,
                          smooth ? nullptr : &f.random_in_collision);
}
void scene_clearance_ours(benchmark::State& s) { scene_ours(s, false); }
void scene_clearance_ours_smooth(benchmark::State& s) { scene_ours(s, true); }
void scene_clearance_ours_first_contact(benchmark::State& s) { scene_ours(s, false, true); }

// FCL on the same bodies and pairs (bench_support.hpp).
void scene_fcl(benchmark::State& state, fcl::GJKSolverType solver, bool smooth) {
  auto& f = scene_fixture();
  if (!f.ok) {
    state.SkipWithError("reference cell did not load");
    return;
  }
  bench::bench_scene_fcl(state, f.scene, smooth ? f.smooth_q : f.random_q, solver,
                         smooth ? nullptr : &f.random_in_collision);
}
void scene_clearance_fcl(benchmark::State& s) { scene_fcl(s, fcl::GST_LIBCCD, false); }
void scene_clearance_fcl_indep(benchmark::State& s) { scene_fcl(s, fcl::GST_INDEP, false); }
void scene_clearance_fcl_smooth(benchmark::State& s) { scene_fcl(s, fcl::GST_LIBCCD, true); }

const int kSceneIterations = std::getenv("VIGIL_BENCH_QUICK") ? 1024 : 3 * 4096;
BENCHMARK(scene_clearance_ours)->Iterations(kSceneIterations)->Unit(benchmark::kMicrosecond);
BENCHMARK(scene_clearance_fcl)->Iterations(kSceneIterations)->Unit(benchmark::kMicrosecond);
BENCHMARK(scene_clearance_ours_first_contact)
    ->Iterations(kSceneIterations)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(scene_clearance_fcl_indep)->Iterations(kSceneIterations)->Unit(benchmark::kMicrosecond);
BENCHMARK(scene_clearance_ours_smooth)->Iterations(kSceneIterations)->Unit(benchmark::kMicrosecond);
BENCHMARK(scene_clearance_fcl_smooth)->Iterations(kSceneIterations)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
