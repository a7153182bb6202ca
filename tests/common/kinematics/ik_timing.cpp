// Quick IK timing (not a test, not run by ctest): ns per solve() and solve_nearest() call
// over seeded random reachable poses. Usage: ik_timing [samples]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

#include "vigil/kinematics/arm.hpp"

int main(int argc, char** argv) {
  using namespace vigil;
  using namespace vigil::kinematics;
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  ArmKinematics k;
  k.T_flange_tool.translate(Vec3(0.0, 0.0, 0.14));
  std::mt19937_64 rng(1);
  std::vector<Iso3, Eigen::aligned_allocator<Iso3>> poses;
  std::vector<ArmJoints> seeds;
  for (int i = 0; i < n; ++i) {
    ArmJoints q;
    for (std::size_t j = 0; j < kArmJoints; ++j)
      q[j] = std::uniform_real_distribution<Scalar>(k.q_min[j], k.q_max[j])(rng);
    poses.push_back(k.tool_pose(q));
    for (auto& v : q) v += 0.01;  // a seed near the answer, as in a straight-line move
    seeds.push_back(q);
  }
  // CPU time of this thread (less sensitive to other load on a shared machine than wall time).
  auto cpu_us = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
  };
  std::size_t total = 0;
  const double c0 = cpu_us();
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) total += k.solve(poses[static_cast<std::size_t>(i)]).q.size();
  auto t1 = std::chrono::steady_clock::now();
  const double c1 = cpu_us();
  int ok = 0;
  for (int i = 0; i < n; ++i) {
    ArmJoints out;
    ok +=
        k.solve_nearest(poses[static_cast<std::size_t>(i)], seeds[static_cast<std::size_t>(i)], out)
            ? 1
            : 0;
  }
  auto t2 = std::chrono::steady_clock::now();
  const double c2 = cpu_us();
  const double us_solve = std::chrono::duration<double, std::micro>(t1 - t0).count() / n;
  const double us_near = std::chrono::duration<double, std::micro>(t2 - t1).count() / n;
  std::printf(
      "samples %d: solve() %.2f us/call wall, %.2f us CPU (%.2f solutions avg); "
      "solve_nearest() %.2f us/call wall, %.2f us CPU (%d found)\n",
      n, us_solve, (c1 - c0) / n, static_cast<double>(total) / n, us_near, (c2 - c1) / n, ok);
  return 0;
}
