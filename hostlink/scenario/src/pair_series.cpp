// Per-pair ground truth for the scenario plot: every pair's clearance recomputed from the
// controller trace's joints with the watchdog's own cell geometry and thresholds.
#include <algorithm>
#include <cmath>
#include <limits>

#include "vigil/cell/cell_model.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/scenario/plot.hpp"
#include "vigil/watchdog/predictive_monitor.hpp"

namespace vigil::scenario {

using text::CsvTable;

Status<ScenarioErr> add_pair_series(const CsvTable& controller,
                                    const std::filesystem::path& cell_dir,
                                    const std::filesystem::path& params_file, std::size_t top,
                                    PlotData& data) {
  const std::filesystem::path dir = cell_dir.empty() ? cell::reference_cell_dir() : cell_dir;
  const std::filesystem::path params = params_file.empty() ? dir / "params.yaml" : params_file;
  auto setup = watchdog::make_predictive(dir, params);
  if (!setup) return ScenarioErr{ScenarioError::Parse, "plot: " + setup.error().message};
  geometry::Scene& scene = *setup->scene;
  const std::size_t dof = std::min<std::size_t>(scene.tree().dof, kMaxJoints);
  std::vector<int> qcol(dof, -1);
  for (std::size_t j = 0; j < dof; ++j) {
    const std::string name = "q" + std::to_string(j + 1) + "_deg";
    qcol[j] = controller.column({name.c_str()});
    if (qcol[j] < 0)
      return ScenarioErr{ScenarioError::Parse, "plot: controller trace has no column " + name};
  }
  std::vector<std::vector<double>> q(dof);
  for (std::size_t j = 0; j < dof; ++j) q[j] = controller.numbers(qcol[j]);
  const std::size_t rows = controller.rows.size(), pairs = scene.pair_count();
  std::vector<PairSeries> all(pairs);
  for (std::size_t p = 0; p < pairs; ++p) {
    all[p].name = scene.pair_name(static_cast<int>(p));
    all[p].d_low_mm = 1e3 * scene.pair(static_cast<int>(p)).d_low;
    all[p].d_high_mm = 1e3 * scene.pair(static_cast<int>(p)).d_high;
    all[p].clearance_mm.assign(rows, std::nan(""));
    all[p].worst = std::numeric_limits<double>::infinity();
  }
  geometry::ClearanceRequest req;
  req.per_pair = true;
  geometry::ClearanceResult res;
  for (std::size_t i = 0; i < rows; ++i) {
    JointArray qi{};
    bool ok = true;
    for (std::size_t j = 0; j < dof; ++j) {
      if (!std::isfinite(q[j][i])) ok = false;
      qi[j] = deg2rad(q[j][i]);  // the trace writes every joint in degrees
    }
    if (!ok) continue;
    scene.clearance(qi, req, res);
    for (std::size_t p = 0; p < pairs; ++p) {
      const double mm = 1e3 * res.pairs[p].distance;
      if (!std::isfinite(mm)) continue;
      PairSeries& s = all[p];
      s.clearance_mm[i] = mm;
      const double band = std::max(s.d_high_mm - s.d_low_mm, 1e-3);
      s.worst = std::min(s.worst, (mm - s.d_low_mm) / band);
    }
  }
  std::sort(all.begin(), all.end(),
            [](const PairSeries& a, const PairSeries& b) { return a.worst < b.worst; });
  all.resize(std::min(top, all.size()));
  data.pairs = std::move(all);
  return {};
}

std::optional<ClosestPair> closest_relative(const std::vector<PairSeries>& pairs) {
  const PairSeries* best = nullptr;
  double min_mm = 0.0;
  for (const PairSeries& p : pairs) {
    if (!std::isfinite(p.worst) || (best != nullptr && p.worst >= best->worst)) continue;
    double m = std::numeric_limits<double>::infinity();
    for (double d : p.clearance_mm) {
      if (std::isfinite(d)) m = std::min(m, d);
    }
    if (!std::isfinite(m)) continue;
    best = &p;
    min_mm = m;
  }
  if (best == nullptr) return std::nullopt;
  return ClosestPair{best->name, min_mm, best->d_low_mm, best->d_high_mm};
}

}  // namespace vigil::scenario
