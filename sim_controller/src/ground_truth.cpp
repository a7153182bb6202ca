// Ground-truth clearance of the emulated robot (docs/scenarios.md, "ground truth").
#include "vigil/sim/ground_truth.hpp"
#include "vigil/cell/scene_from_cell.hpp"

#include <cmath>

#include "vigil/core/clock.hpp"
#include "vigil/geometry/scene.hpp"

namespace vigil::sim {

const char* to_string(GroundTruthError e) noexcept {
  switch (e) {
    case GroundTruthError::Scene:
      return "ground-truth scene could not be built";
  }
  return "unknown ground-truth error";
}

GroundTruth::~GroundTruth() = default;

Result<std::unique_ptr<GroundTruth>, Error<GroundTruthError>> GroundTruth::create(
    const cell::CellModel& cell, const GroundTruthOptions& options) {
  auto scene = cell::scene_from_cell(cell);
  if (!scene)
    return Error<GroundTruthError>{GroundTruthError::Scene,
                                   "ground truth: " + scene.error().message};
  std::unique_ptr<GroundTruth> g(new GroundTruth());
  g->scene_ = std::make_unique<geometry::Scene>(std::move(*scene));
  g->request_ = std::make_unique<geometry::ClearanceRequest>();
  g->request_->per_pair = false;  // closest pair exact, the others proven lower bounds
  g->request_->skip_beyond = options.exact_within_m > 0.0 ? options.exact_within_m
                                                          : std::numeric_limits<Scalar>::infinity();
  g->result_ = std::make_unique<geometry::ClearanceResult>();
  return g;
}

const GroundTruthSample& GroundTruth::update(const JointArray& q_true_rad) noexcept {
  const std::int64_t t0 = monotonic_ns();
  scene_->clearance(q_true_rad, *request_, *result_);
  cost_.record_ns(monotonic_ns() - t0);
  const geometry::ClearanceResult& r = *result_;
  GroundTruthSample s;
  s.clearance_m =
      std::isnan(r.min_distance) ? -std::numeric_limits<Scalar>::infinity() : r.min_distance;
  s.exact = r.min_exact;
  s.pair = r.closest_pair;
  bool failed = std::isnan(r.min_distance);
  for (std::size_t i = 0; i < r.under_low.size() && !failed; ++i) {
    const auto st = r.pairs[r.under_low[i]].status;
    failed = st == geometry::DistanceStatus::IterationLimit ||
             st == geometry::DistanceStatus::InvalidInput;
  }
  s.contact = r.collision || s.clearance_m < 0.0 || failed;
  if (failed) ++failed_;
  if (s.contact) {
    if (contacts_ == 0) first_contact_s_ = static_cast<double>(cycles_) * cycle_s_;
    ++contacts_;
  }
  if (s.clearance_m < min_clearance_m_) {
    min_clearance_m_ = s.clearance_m;
    min_pair_ = s.pair;
  }
  ++cycles_;
  last_ = s;
  return last_;
}

GroundTruthSample GroundTruth::prime(const JointArray& q_rad) noexcept {
  scene_->clearance(q_rad, *request_, *result_);
  GroundTruthSample s;
  s.clearance_m = result_->min_distance;
  s.exact = result_->min_exact;
  s.pair = result_->closest_pair;
  s.contact = result_->collision || s.clearance_m < 0.0;
  return s;
}

std::size_t GroundTruth::pair_count() const noexcept { return scene_->pair_count(); }

std::string GroundTruth::pair_name(int pair) const {
  if (pair < 0 || static_cast<std::size_t>(pair) >= scene_->pair_count()) return {};
  return scene_->pair_name(pair);
}

double GroundTruth::last_clearance_mm() const noexcept {
  if (cycles_ == 0) return std::numeric_limits<double>::quiet_NaN();
  return last_.clearance_m * 1000.0;
}

}  // namespace vigil::sim
