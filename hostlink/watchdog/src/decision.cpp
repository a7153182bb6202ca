// Graded response: beep level from eq. 5 on closing pairs, speed law from the stopping
// distance, e-stop when d_low would be crossed before the robot could stop.
#include "vigil/watchdog/decision.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {

Scalar constraint_fc(Scalar d, Scalar d_low, Scalar d_high, Scalar gamma) noexcept {
  if (!std::isfinite(d)) return d > 0 ? 1.0 : 0.0;
  if (d < d_low) return 0.0;
  if (d > d_high || !(d_high > d_low)) return 1.0;
  const Scalar x = (d - d_low) / (d_high - d_low);
  const Scalar f = std::pow(std::sin(0.5 * kPi * x), std::max(gamma, 0.0));
  return std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 0.0;
}

std::uint8_t beep_level_for(Scalar d, Scalar d_low, Scalar d_high, Scalar gamma) noexcept {
  const Scalar f = constraint_fc(d, d_low, d_high, gamma);
  const Scalar level = std::ceil(10.0 * (1.0 - f) - 1e-9);
  return static_cast<std::uint8_t>(std::clamp(level, 0.0, 10.0));
}

Scalar stoppable_speed(Scalar distance, Scalar reaction_s, Scalar decel) noexcept {
  if (!(distance > 0.0) || !(decel > 0.0)) return 0.0;
  if (!std::isfinite(distance)) return std::numeric_limits<Scalar>::infinity();
  const Scalar t = std::max(reaction_s, 0.0);
  const Scalar at = decel * t;
  return std::max(0.0, -at + std::sqrt(at * at + 2.0 * decel * distance));
}

Scalar stopping_distance(Scalar v, Scalar reaction_s, Scalar decel) noexcept {
  v = std::max(v, 0.0);
  if (!(decel > 0.0)) return std::numeric_limits<Scalar>::infinity();
  return v * std::max(reaction_s, 0.0) + v * v / (2.0 * decel);
}

void Decider::reset() noexcept {
  const DecisionConfig c = config_;
  *this = Decider(c);
}

namespace {

/// The pairs that head closer: raw beep level, worst pair, smallest predicted clearance, and
/// a pair already inside d_low and still closing (the e-stop's cause).
void assess_pairs(const SweptResult& swept, const ClearanceOracle& oracle,
                  const DecisionConfig& config, SweepAssessment& a) noexcept {
  DecisionDetail& d = a.detail;
  for (std::size_t p = 0; p < swept.pair_count; ++p) {
    const PairSweep& ps = swept.pairs[p];
    // An unproven segment is treated like a violation there (fail safe), under its own cause.
    const bool violation = ps.sigma_violation < kNoViolation;
    const bool unproven = ps.sigma_unproven < kNoViolation;
    const bool closer =
        violation || unproven || ps.min_sample_m < ps.now_m - config.closer_epsilon_m;
    if (!closer) continue;  // moving away or parallel: silent
    d.heading_closer = true;
    // Already inside d_low and still closing: stop now, whatever the distance (d_low is
    // "never enter"; a slow creep would otherwise keep its violation just ahead).
    if ((violation || unproven) && ps.now_m < oracle.d_low(p)) {
      a.estop = true;
      if (a.inside_pair < 0 || violation) {
        a.inside_pair = static_cast<int>(p);
        a.inside_cause = violation ? Cause::PredictedViolation : Cause::Unproven;
      }
    }
    Scalar c = ps.min_sample_m;
    if (violation || unproven) c = std::min(c, oracle.d_low(p) - 1e-6);
    const std::uint8_t lvl = beep_level_for(c, oracle.d_low(p), oracle.d_high(p), config.gamma_c);
    if (lvl > d.raw_beep || (lvl == d.raw_beep && c < d.predicted_clearance_m)) {
      d.raw_beep = std::max(d.raw_beep, lvl);
      d.worst_pair = static_cast<int>(p);
    }
    d.predicted_clearance_m = std::min(d.predicted_clearance_m, c);
  }
}

/// The point ahead to stop before: the earlier of a predicted violation and an unproven
/// segment; an e-stop when it is within the stopping distance and margin.
void assess_ahead(const SweptResult& swept, const MotionContext& ctx, SweepAssessment& a) noexcept {
  DecisionDetail& d = a.detail;
  Scalar sigma = kNoViolation;
  if (swept.first_violation_pair >= 0) {
    sigma = swept.first_violation_sigma;
    d.cause = Cause::PredictedViolation;
    d.cause_pair = swept.first_violation_pair;
  }
  if (swept.first_unproven_pair >= 0 && swept.first_unproven_sigma < sigma) {
    sigma = swept.first_unproven_sigma;
    d.cause = Cause::Unproven;
    d.cause_pair = swept.first_unproven_pair;
  }
  if (d.cause != Cause::None) {
    d.violation_ahead = true;
    d.distance_to_violation = std::max(sigma - ctx.sigma_origin, 0.0);
    if (d.distance_to_violation <= ctx.stop_distance + ctx.margin) a.estop = true;
  }
  if (a.inside_pair >= 0) {
    d.cause = a.inside_cause;
    d.cause_pair = a.inside_pair;
  }
}

}  // namespace

SweepAssessment assess_sweep(const SweptResult& swept, const ClearanceOracle& oracle,
                             const MotionContext& ctx, const DecisionConfig& config) noexcept {
  SweepAssessment a;
  if (!swept.ok) {
    // A failed geometry query counts as a collision: stop.
    a.estop = true;
    a.detail.raw_beep = 10;
    a.detail.cause = Cause::QueryFailed;
    return a;
  }
  assess_pairs(swept, oracle, config, a);
  assess_ahead(swept, ctx, a);
  return a;
}

void Decider::step_beep(const SweepAssessment& a, bool swept_ok, const ClearanceOracle& oracle,
                        std::int64_t now, Decision& out) noexcept {
  const DecisionDetail& d = a.detail;
  const std::uint8_t raw = d.raw_beep;
  // Beep level: rises at once, falls only after a hold time and by a clearance band.
  if (raw >= beep_) {
    beep_ = raw;
    beep_since_ns_ = now;
  } else if (now - beep_since_ns_ >= config_.beep_hold_ns) {
    std::uint8_t leave = 0;
    if (swept_ok && d.worst_pair >= 0) {
      const auto p = static_cast<std::size_t>(d.worst_pair);
      leave = beep_level_for(d.predicted_clearance_m - config_.beep_leave_band_m, oracle.d_low(p),
                             oracle.d_high(p), config_.gamma_c);
    }
    const std::uint8_t next = std::max(raw, leave);
    if (next < beep_) {
      beep_ = next;
      beep_since_ns_ = now;
    }
  }
  if (a.estop) beep_ = 10;
  const bool was_warning = warned_;
  warned_ = beep_ > 0;
  if (warned_ && !was_warning) ++warnings_;
  out.beep_level = beep_;
  if (beep_ > 0) out.message_code = config_.message_warning;
}

void Decider::step_speed(const MotionContext& ctx, Scalar dt_s, DecisionDetail& d,
                         Decision& out) noexcept {
  const std::int64_t now = ctx.now_ns;
  if (!speed_active_) baseline_pct_ = std::clamp(ctx.monitor_cmd_pct, 0.0, 100.0);
  Scalar target = baseline_pct_;
  if (d.violation_ahead && ctx.speed_per_pct > 0.0) {
    const Scalar room = d.distance_to_violation - ctx.margin;
    d.allowed_speed = stoppable_speed(room, ctx.reaction_s, ctx.slow_decel);
    target = std::clamp(d.allowed_speed / ctx.speed_per_pct, 0.0, baseline_pct_);
    if (target < 1.0) target = 0.0;  // below 1 %: hold still, not creep
  }
  const Scalar current = speed_active_ ? speed_pct_ : baseline_pct_;
  if (target < current - 1e-9) {
    speed_pct_ = target;
    speed_since_ns_ = now;
    if (!speed_active_ || sent_pct_ - target >= config_.speed_min_step_pct || target == 0.0) {
      speed_active_ = true;
      sent_pct_ = target;
      out.set_monitor_speed = true;
      ++speed_requests_;
    }
  } else if (speed_active_ && d.violation_ahead && target < current + config_.speed_min_step_pct) {
    speed_since_ns_ = now;  // still needed at about this level: keep holding
  } else if (speed_active_ && now - speed_since_ns_ >= config_.speed_hold_ns) {
    speed_pct_ = std::min(target, speed_pct_ + config_.speed_release_pct_per_s * dt_s);
    if (speed_pct_ >= baseline_pct_ - 1e-9) {
      speed_active_ = false;
      sent_pct_ = baseline_pct_;
      out.set_monitor_speed = true;
      out.monitor_speed_pct = baseline_pct_;
      ++speed_requests_;
    } else if (speed_pct_ - sent_pct_ >= config_.speed_min_step_pct) {
      sent_pct_ = speed_pct_;
      out.set_monitor_speed = true;
      ++speed_requests_;
    }
  }
  if (speed_active_) {
    out.monitor_speed_pct = speed_pct_;
    if (out.message_code == 0 || out.message_code == config_.message_warning)
      out.message_code = config_.message_slowdown;
  }
}

Decision Decider::decide(const SweptResult& swept, const ClearanceOracle& oracle,
                         const MotionContext& ctx, DecisionDetail* detail) noexcept {
  const std::int64_t now = ctx.now_ns;
  const Scalar dt_s =
      last_ns_ != 0 ? std::clamp(static_cast<Scalar>(now - last_ns_) * 1e-9, 0.0, 1.0) : 0.0;
  last_ns_ = now;
  if (!swept.ok) ++query_failures_;
  SweepAssessment a = assess_sweep(swept, oracle, ctx, config_);
  Decision out;
  step_beep(a, swept.ok, oracle, now, out);
  // AUTO: speed law. Only a predicted d_low violation ahead (of a closing pair) slows down.
  // Nothing is requested while the e-stop is latched: the robot stands, and a release to the
  // operator's speed would only be noise (and a surprise when the latch is reset).
  if (ctx.mode == OperatingMode::Auto && swept.ok && !ctx.estop_latched) {
    step_speed(ctx, dt_s, a.detail, out);
  } else if (ctx.mode == OperatingMode::Manual && speed_active_) {
    speed_active_ = false;  // the controller rejects speed changes in MANUAL
  }
  if (a.estop) {
    out.estop = true;
    out.message_code = swept.ok ? config_.message_estop : config_.message_query_failed;
    if (!estop_ && !ctx.estop_latched) ++estops_;
  }
  estop_ = a.estop;
  out.slowing = speed_active_;
  if (detail) *detail = a.detail;
  return out;
}

}  // namespace vigil::watchdog
