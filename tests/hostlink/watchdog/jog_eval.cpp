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

#include "closed_loop.hpp"
#include "fw_traces.hpp"
#include "jog_traces.hpp"

using namespace vigil;
using namespace vigil::watchdog;
using testing::TraceMode;

namespace {

void merge(testing::EvalRow& r, const testing::EvalRow& one) {
  r.decisions += one.decisions;
  r.correct += one.correct;
  r.standstill += one.standstill;
  r.err_mm.insert(r.err_mm.end(), one.err_mm.begin(), one.err_mm.end());
  r.err_deg.insert(r.err_deg.end(), one.err_deg.begin(), one.err_deg.end());
}

std::string head_line(const char* what, Scalar noise, Scalar horizon, const JogFitConfig& cfg) {
  char head[300];
  std::snprintf(head, sizeof head,
                "### %s\n\nnoise amplitude %.2e rad (+ white %.2e), horizon %.3f s, window %zu "
                "samples @ 32 ms\n\n",
                what, noise, noise / 4, horizon, cfg.window);
  return head;
}

std::string table(const std::map<std::string, testing::EvalRow>& rows, const testing::EvalRow& all,
                  const std::string& head) {
  std::ostringstream t;
  t << head
    << "| jog mode | decisions | model correct | standstill (moving) | TCP error p50 mm | p95 mm | "
       "max mm | rotation error p95 deg | max deg |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  auto line = [&](const testing::EvalRow& r) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "| %s | %zu | %.1f %% | %zu | %.2f | %.2f | %.2f | %.3f | %.3f |\n",
                  r.label.c_str(), r.decisions,
                  100.0 * static_cast<double>(r.correct) /
                      static_cast<double>(std::max<std::size_t>(r.decisions, 1)),
                  r.standstill, testing::percentile(r.err_mm, 0.5),
                  testing::percentile(r.err_mm, 0.95), testing::percentile(r.err_mm, 1.0),
                  testing::percentile(r.err_deg, 0.95), testing::percentile(r.err_deg, 1.0));
    t << buf;
  };
  for (const auto& [k, r] : rows) line(r);
  line(all);
  return t.str();
}

}  // namespace

int main(int argc, char** argv) {
  Scalar noise = 2e-4, horizon = 0.32;
  std::string md;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--noise" && i + 1 < argc)
      noise = std::atof(argv[++i]);
    else if (a == "--horizon" && i + 1 < argc)
      horizon = std::atof(argv[++i]);
    else if (a == "--markdown" && i + 1 < argc)
      md = argv[++i];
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
            const int ax =
                mode == TraceMode::WorldRotate || mode == TraceMode::ToolRotate ? axis + 3 : axis;
            const auto tr = testing::make_trace(arm, q0, mode, ax, dir, o);
            auto& row = rows[testing::to_string(mode)];
            row.label = testing::to_string(mode);
            testing::EvalRow one;
            testing::evaluate(arm, tr, cfg, horizon, one);
            for (auto* r : {&row, &all}) merge(*r, one);
          }
        }
      }
    }
  }
  std::string report = table(rows, all, head_line("kinematic generator", noise, horizon, cfg));
  std::printf("%s\n", report.c_str());

  // Firmware-generated traces: the real Controller in virtual time, noise on.
  auto cell = cell::load_cell(cell::reference_cell_dir());
  if (!cell) {
    std::fprintf(stderr, "jog_eval: %s\n", cell.error().message.c_str());
    return 1;
  }
  auto params = load_watchdog_params(cell::reference_cell_dir() / "params.yaml", *cell);
  if (!params) {
    std::fprintf(stderr, "jog_eval: %s\n", params.error().message.c_str());
    return 1;
  }
  for (Scalar amp_deg : {0.005, 0.02}) {
    auto fcfg = testing::controller_config(*cell, params->controller, true);
    fcfg.noise.amplitude_rad = deg2rad(amp_deg);
    std::map<std::string, testing::EvalRow> frows;
    testing::EvalRow fall;
    fall.label = "all";
    std::uint64_t fseed = 1;
    for (const Vec3& p : {Vec3(0.42, 0.0, 0.40), Vec3(0.35, 0.20, 0.45), Vec3(0.30, -0.20, 0.50),
                          Vec3(0.45, 0.10, 0.35)}) {
      Iso3 T = Iso3::Identity();
      T.linear() = Quat(0.0, 0.0, 1.0, 0.0).toRotationMatrix();
      T.translation() = p;
      ArmJoints qa{};
      if (!cell->arm.solve_nearest(T, motion::arm_part(cell->home), qa)) continue;
      JointArray q0 = cell->home;
      for (std::size_t j = 0; j < 6; ++j) q0[j] = qa[j];
      for (Scalar pct : {30.0, 100.0}) {
        for (auto mode : {TraceMode::Joint, TraceMode::WorldTranslate, TraceMode::WorldRotate,
                          TraceMode::ToolTranslate, TraceMode::ToolRotate}) {
          const int axes = mode == TraceMode::Joint ? 7 : 3;
          for (int axis = 0; axis < axes; ++axis) {
            for (int dir : {-1, +1}) {
              const int ax =
                  mode == TraceMode::WorldRotate || mode == TraceMode::ToolRotate ? axis + 3 : axis;
              const auto tr = testing::make_fw_trace(fcfg, q0, mode, ax, dir, pct, 1.5, ++fseed);
              const std::string label =
                  mode == TraceMode::Joint
                      ? std::string("joint ") +
                            (axis < 6 ? "J" + std::to_string(axis + 1) : std::string("table"))
                      : testing::to_string(mode);
              auto& row = frows[label];
              row.label = label;
              testing::EvalRow one;
              testing::evaluate(cell->arm, tr, params->jog, horizon, one, &params->controller.jog);
              for (auto* r : {&row, &fall}) merge(*r, one);
            }
          }
        }
      }
    }
    char h[200];
    std::snprintf(h, sizeof h, "firmware Controller, virtual time, noise %.3f deg", amp_deg);
    const std::string ft = table(frows, fall, head_line(h, deg2rad(amp_deg), horizon, params->jog));
    std::printf("%s\n", ft.c_str());
    report += "\n" + ft;
  }
  if (!md.empty()) {
    std::ofstream f(md);
    if (!f) {
      std::fprintf(stderr, "jog_eval: cannot write %s\n", md.c_str());
      return 1;
    }
    f << report;
  }
  return 0;
}
