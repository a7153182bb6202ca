// jog_eval: model-selection accuracy and horizon prediction error of the jog identifier on
// generated traces of every jog mode (kinematic generator, firmware-like vibration noise).
// Usage: jog_eval [--noise RAD] [--horizon S] [--markdown FILE]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "jog_traces.hpp"

using namespace vigil;
using namespace vigil::watchdog;
using testing::TraceMode;

int main(int argc, char** argv) {
  Scalar noise = 2e-4, horizon = 0.32;
  std::string md;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--noise" && i + 1 < argc) noise = std::atof(argv[++i]);
    else if (a == "--horizon" && i + 1 < argc) horizon = std::atof(argv[++i]);
    else if (a == "--markdown" && i + 1 < argc) md = argv[++i];
    else {
      std::fprintf(stderr, "usage: jog_eval [--noise RAD] [--horizon S] [--markdown FILE]\n");
      return 2;
    }
  }
  kinematics::ArmKinematics arm;
  arm.T_flange_tool.translation() = Vec3(0.0, 0.05, 0.12);
  const JointArray poses[] = {
      {0.3, -0.9, 2.4, 0.4, 0.9, 0.2, 0.0, 0.0},
      {-0.6, -1.2, 2.0, -0.5, 1.2, -0.4, 0.3, 0.0},
      {1.0, -0.7, 2.6, 1.0, -0.8, 0.6, -0.5, 0.0},
      {0.0, -1.0, 2.2, 0.0, 0.6, 0.0, 0.0, 0.0},
  };
  const JogFitConfig cfg;
  std::map<std::string, testing::EvalRow> rows;
  testing::EvalRow all;
  all.label = "all";
  std::uint64_t seed = 100;
  for (Scalar speed : {0.2, 0.6, 1.0}) {
    for (const auto& q0 : poses) {
      for (auto mode : {TraceMode::Joint, TraceMode::WorldTranslate, TraceMode::WorldRotate,
                        TraceMode::ToolTranslate, TraceMode::ToolRotate}) {
        const int axes = mode == TraceMode::Joint ? 7 : 3;
        for (int axis = 0; axis < axes; ++axis) {
          for (int dir : {-1, +1}) {
            testing::TraceOptions o;
            o.noise_rad = noise;
            o.speed_frac = speed;
            o.seed = ++seed;
            o.duration_s = 1.5;
            const int ax = mode == TraceMode::WorldRotate || mode == TraceMode::ToolRotate ? axis + 3 : axis;
            const auto tr = testing::make_trace(arm, q0, mode, ax, dir, o);
            auto& row = rows[testing::to_string(mode)];
            row.label = testing::to_string(mode);
            testing::EvalRow one;
            testing::evaluate(arm, tr, cfg, horizon, one);
            for (auto* r : {&row, &all}) {
              r->decisions += one.decisions;
              r->correct += one.correct;
              r->standstill += one.standstill;
              r->err_mm.insert(r->err_mm.end(), one.err_mm.begin(), one.err_mm.end());
              r->err_deg.insert(r->err_deg.end(), one.err_deg.begin(), one.err_deg.end());
            }
          }
        }
      }
    }
  }
  std::ostringstream t;
  t << "| jog mode | decisions | model correct | standstill (moving) | TCP error p50 mm | p95 mm | max mm | rotation error p95 deg | max deg |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  auto line = [&](const testing::EvalRow& r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "| %s | %zu | %.1f %% | %zu | %.2f | %.2f | %.2f | %.3f | %.3f |\n", r.label.c_str(),
                  r.decisions, 100.0 * static_cast<double>(r.correct) / static_cast<double>(std::max<std::size_t>(r.decisions, 1)),
                  r.standstill, testing::percentile(r.err_mm, 0.5), testing::percentile(r.err_mm, 0.95),
                  testing::percentile(r.err_mm, 1.0), testing::percentile(r.err_deg, 0.95),
                  testing::percentile(r.err_deg, 1.0));
    t << buf;
  };
  for (const auto& [k, r] : rows) line(r);
  line(all);
  char head[200];
  std::snprintf(head, sizeof head, "noise amplitude %.2e rad (+ white %.2e), horizon %.3f s, window %zu samples @ 32 ms\n\n",
                noise, noise / 4, horizon, cfg.window);
  std::printf("%s%s", head, t.str().c_str());
  if (!md.empty()) {
    std::ofstream f(md);
    if (!f) {
      std::fprintf(stderr, "jog_eval: cannot write %s\n", md.c_str());
      return 1;
    }
    f << head << t.str();
  }
  return 0;
}
