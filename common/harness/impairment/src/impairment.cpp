// Link impairment: the per-packet model, flag parsing and the timeline file.
#include "vigil/impairment/impairment.hpp"

#include "vigil/core/parse_number.hpp"
#include "vigil/core/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace vigil::wire {

const char* to_string(ImpairmentError e) noexcept {
  switch (e) {
    case ImpairmentError::BadValue:
      return "bad_value";
    case ImpairmentError::TooMany:
      return "too_many";
    case ImpairmentError::TimelineFile:
      return "timeline_file";
  }
  return "invalid";
}

bool ImpairmentPlan::active(Direction d) const noexcept {
  const auto i = static_cast<std::size_t>(d);
  if (base[i].any() || !outages[i].empty()) return true;
  for (const auto& e : timeline) {
    if ((e.directions & (1u << i)) && e.set != 0) return true;
  }
  return false;
}

// ---- model -----------------------------------------------------------------------------

ImpairmentModel::ImpairmentModel(const ImpairmentPlan& plan, Direction dir,
                                 std::int64_t start_ns) noexcept
    : plan_(&plan), dir_(dir) {
  ImpairmentModel::start(start_ns);
}

void ImpairmentModel::start(std::int64_t start_ns) noexcept {
  start_ns_ = start_ns;
  next_entry_ = 0;
  bad_state_ = false;
  last_fifo_release_ns_ = 0;
  if (plan_ == nullptr) return;
  current_ = plan_->base[static_cast<std::size_t>(dir_)];
  rng_ = SplitMix64(plan_->seed * 0x9E3779B97F4A7C15ULL +
                    (dir_ == Direction::Tx ? 0x1234567ULL : 0x7654321ULL));
  active_ = plan_->active(dir_);
}

const ImpairmentSettings& ImpairmentModel::settings_at(std::int64_t now_ns) noexcept {
  if (plan_ == nullptr) return current_;
  const std::int64_t t = now_ns - start_ns_;
  const auto bit = static_cast<std::uint8_t>(1u << static_cast<unsigned>(dir_));
  while (next_entry_ < plan_->timeline.size() && plan_->timeline[next_entry_].at_ns <= t) {
    const TimelineEntry& e = plan_->timeline[next_entry_++];
    if (!(e.directions & bit)) continue;
    if (e.set & TimelineEntry::kDelay) current_.delay_ms = e.values.delay_ms;
    if (e.set & TimelineEntry::kJitter) current_.jitter_ms = e.values.jitter_ms;
    if (e.set & TimelineEntry::kLoss) current_.loss = e.values.loss;
    if (e.set & TimelineEntry::kBurst) current_.burst = e.values.burst;
    if (e.set & TimelineEntry::kDuplicate) current_.duplicate = e.values.duplicate;
    if (e.set & TimelineEntry::kReorder) current_.reorder = e.values.reorder;
    if (e.set & TimelineEntry::kReorderExtra) current_.reorder_extra_ms = e.values.reorder_extra_ms;
  }
  return current_;
}

bool ImpairmentModel::in_outage(std::int64_t t_ns) const noexcept {
  if (plan_ == nullptr) return false;
  const std::int64_t t = t_ns - start_ns_;
  for (const auto& w : plan_->outages[static_cast<std::size_t>(dir_)]) {
    if (t >= w.start_ns && t < w.start_ns + w.duration_ns) return true;
  }
  return false;
}

bool ImpairmentModel::lose() noexcept {
  const double p = current_.loss;
  if (p <= 0.0) {
    bad_state_ = false;
    return false;
  }
  if (p >= 1.0) return true;
  if (current_.burst <= 1.0) return rng_.uniform() < p;
  // Gilbert model: every packet in the bad state is lost; mean burst = 1 / p_exit and the
  // stationary loss fraction p_enter / (p_enter + p_exit) = p.
  const double p_exit = 1.0 / current_.burst;
  const double p_enter = std::min(1.0, p * p_exit / (1.0 - p));
  const double u = rng_.uniform();
  if (bad_state_) {
    if (u < p_exit) bad_state_ = false;
  } else if (u < p_enter) {
    bad_state_ = true;
  }
  return bad_state_;
}

Fate ImpairmentModel::offer(std::int64_t now_ns) noexcept {
  Fate f;
  if (!active_) {
    f.copies = 1;
    f.release_ns[0] = now_ns;
    return f;
  }
  const ImpairmentSettings& s = settings_at(now_ns);
  if (in_outage(now_ns)) {
    f.drop = Fate::Drop::Outage;
    return f;
  }
  // Always draw the same number of random numbers per packet, so one setting does not shift
  // the random sequence of the others.
  const bool lost = lose();
  const double u_jitter = rng_.uniform();
  const double u_dup = rng_.uniform();
  const double u_reorder = rng_.uniform();
  if (lost) {
    f.drop = Fate::Drop::Lost;
    return f;
  }
  const auto ms = [](double v) { return static_cast<std::int64_t>(std::llround(v * 1e6)); };
  std::int64_t release = now_ns + ms(s.delay_ms) + ms(s.jitter_ms * u_jitter);
  if (u_reorder < s.reorder) {
    // Held back past the FIFO: the next packets overtake it.
    f.reordered = true;
    release += ms(s.reorder_extra_ms);
  } else {
    // A link keeps order: jitter never reorders on its own.
    release = std::max(release, last_fifo_release_ns_);
    last_fifo_release_ns_ = release;
  }
  f.copies = 1;
  f.release_ns[0] = release;
  if (u_dup < s.duplicate) {
    f.copies = 2;
    f.release_ns[1] = release;
  }
  return f;
}

// ---- parsing ---------------------------------------------------------------------------

namespace {

using Err = Error<ImpairmentError>;

/// The strict number parser (vigil/core/parse_number.hpp): whole text, finite, decimal.
bool parse_double(const std::string& s, double& out) {
  const auto r = vigil::parse_double(s);
  if (!r) return false;
  out = *r;
  return true;
}

/// Splits an optional "tx:" / "rx:" prefix; returns the direction mask.
std::uint8_t split_direction(std::string& v) {
  if (v.rfind("tx:", 0) == 0) {
    v = v.substr(3);
    return 1;
  }
  if (v.rfind("rx:", 0) == 0) {
    v = v.substr(3);
    return 2;
  }
  return 3;
}

struct FieldSpec {
  const char* flag;  // --link-<flag>
  const char* key;   // timeline key
  std::uint16_t bit;
  double min, max;
  double ImpairmentSettings::*member;
};
constexpr FieldSpec kFields[] = {
    {"delay-ms", "delay_ms", TimelineEntry::kDelay, 0.0, 60'000.0, &ImpairmentSettings::delay_ms},
    {"jitter-ms", "jitter_ms", TimelineEntry::kJitter, 0.0, 60'000.0,
     &ImpairmentSettings::jitter_ms},
    {"loss", "loss", TimelineEntry::kLoss, 0.0, 1.0, &ImpairmentSettings::loss},
    {"burst", "burst", TimelineEntry::kBurst, 1.0, 1e6, &ImpairmentSettings::burst},
    {"duplicate", "duplicate", TimelineEntry::kDuplicate, 0.0, 1.0, &ImpairmentSettings::duplicate},
    {"reorder", "reorder", TimelineEntry::kReorder, 0.0, 1.0, &ImpairmentSettings::reorder},
    {"reorder-extra-ms", "reorder_extra_ms", TimelineEntry::kReorderExtra, 0.0, 60'000.0,
     &ImpairmentSettings::reorder_extra_ms},
};

std::string range_text(const FieldSpec& f) {
  char b[96];
  std::snprintf(b, sizeof b, "a number in [%g, %g]", f.min, f.max);
  return b;
}

Status<Err> add_outage(ImpairmentPlan& plan, std::uint8_t dirs, double start_s, double dur_s,
                       const std::string& where) {
  if (start_s < 0.0 || dur_s <= 0.0 || start_s > 1e6 || dur_s > 1e6) {
    return Err{ImpairmentError::BadValue, where + ": outage needs START_S >= 0 and DURATION_S > 0"};
  }
  for (std::size_t d = 0; d < 2; ++d) {
    if (!(dirs & (1u << d))) continue;
    OutageWindow w{static_cast<std::int64_t>(std::llround(start_s * 1e9)),
                   static_cast<std::int64_t>(std::llround(dur_s * 1e9))};
    if (!plan.outages[d].push_back(w)) {
      return Err{ImpairmentError::TooMany,
                 where + ": more than " + std::to_string(kMaxLinkOutages) + " outages"};
    }
  }
  return {};
}

}  // namespace

Status<Err> apply_link_flag(ImpairmentPlan& plan, const std::string& flag,
                            const std::string& value_in) {
  std::string value = value_in;
  const std::string where = "--link-" + flag + " " + value_in;
  if (flag == "seed") {
    const auto s = parse_int<std::uint64_t>(value);
    if (!s) {
      return Err{ImpairmentError::BadValue,
                 describe_number_error("--link-seed", value, s.error(),
                                       "an integer in [0, 18446744073709551615]")};
    }
    plan.seed = *s;
    return {};
  }
  if (flag == "timeline") return load_timeline(plan, value);
  const std::uint8_t dirs = split_direction(value);
  if (flag == "outage") {
    const auto colon = value.find(':');
    double start = 0, dur = 0;
    if (colon == std::string::npos || !parse_double(value.substr(0, colon), start) ||
        !parse_double(value.substr(colon + 1), dur)) {
      return Err{ImpairmentError::BadValue, where + ": expected [tx:|rx:]START_S:DURATION_S"};
    }
    return add_outage(plan, dirs, start, dur, where);
  }
  for (const auto& f : kFields) {
    if (flag != f.flag) continue;
    double v = 0;
    if (!parse_double(value, v) || v < f.min || v > f.max) {
      return Err{ImpairmentError::BadValue, where + ": expected [tx:|rx:]" + range_text(f)};
    }
    for (std::size_t d = 0; d < 2; ++d) {
      if (dirs & (1u << d)) plan.base[d].*(f.member) = v;
    }
    return {};
  }
  return Err{ImpairmentError::BadValue, "unknown option --link-" + flag};
}

Status<Err> parse_timeline(ImpairmentPlan& plan, const std::string& text,
                           const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  ImpairmentPlan out = plan;  // nothing half-applied: commit only when the whole file is good
  std::int64_t last_at = -1;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = origin + ":" + std::to_string(line_no);
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::string time_tok;
    if (!(ls >> time_tok)) continue;
    double t_s = 0;
    if (!parse_double(time_tok, t_s) || t_s < 0.0 || t_s > 1e6) {
      return Err{ImpairmentError::TimelineFile,
                 where + ": expected a time in seconds >= 0, got '" + time_tok + "'"};
    }
    const auto at_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    if (at_ns < last_at) {
      return Err{ImpairmentError::TimelineFile,
                 where + ": times must not decrease (" + time_tok + ")"};
    }
    last_at = at_ns;
    TimelineEntry e;
    e.at_ns = at_ns;
    std::string kv;
    bool any = false;
    std::uint8_t dirs = 3;
    double outage_s = 0.0;  // applied after the line is read: dir= may come after it
    while (ls >> kv) {
      any = true;
      const auto eq = kv.find('=');
      if (eq == std::string::npos) {
        return Err{ImpairmentError::TimelineFile, where + ": expected key=value, got '" + kv + "'"};
      }
      std::string key = kv.substr(0, eq);
      std::string value = kv.substr(eq + 1);
      if (key == "dir") {
        if (value == "tx")
          dirs = 1;
        else if (value == "rx")
          dirs = 2;
        else if (value == "both")
          dirs = 3;
        else
          return Err{ImpairmentError::TimelineFile, where + ": dir must be tx, rx or both"};
        continue;
      }
      if (key == "outage_s") {
        if (!parse_double(value, outage_s) || outage_s <= 0.0) {
          return Err{ImpairmentError::TimelineFile, where + ": outage_s: expected seconds > 0"};
        }
        continue;
      }
      const FieldSpec* spec = nullptr;
      for (const auto& f : kFields) {
        if (key == f.key) spec = &f;
      }
      if (spec == nullptr) {
        return Err{ImpairmentError::TimelineFile,
                   where + ": unknown key '" + key +
                       "' (known: delay_ms jitter_ms loss burst duplicate reorder reorder_extra_ms "
                       "outage_s dir)"};
      }
      double v = 0;
      if (!parse_double(value, v) || v < spec->min || v > spec->max) {
        return Err{ImpairmentError::TimelineFile,
                   where + ": " + key + ": expected " + range_text(*spec)};
      }
      e.set |= spec->bit;
      e.values.*(spec->member) = v;
    }
    if (!any) return Err{ImpairmentError::TimelineFile, where + ": a time without settings"};
    if (outage_s > 0.0) {
      auto st = add_outage(out, dirs, t_s, outage_s, where);
      if (!st.ok()) return Err{st.error().code, st.error().message};
    }
    e.directions = dirs;
    if (e.set != 0 && !out.timeline.push_back(e)) {
      return Err{
          ImpairmentError::TooMany,
          where + ": more than " + std::to_string(kMaxLinkTimelineEntries) + " timeline entries"};
    }
  }
  plan = out;
  return {};
}

Status<Err> load_timeline(ImpairmentPlan& plan, const std::string& file) {
  auto text = read_text_file(file, kMaxScenarioFileBytes);
  if (!text) return Err{ImpairmentError::TimelineFile, "link timeline " + text.error().message};
  return parse_timeline(plan, *text, file);
}

Result<std::size_t, Err> parse_impairment_option(std::span<const std::string> args, std::size_t i,
                                                 ImpairmentPlan& plan) {
  const std::string& a = args[i];
  if (a.rfind("--link-", 0) != 0) return std::size_t{0};
  std::string name = a.substr(7);
  std::string value;
  std::size_t used = 2;
  if (const auto eq = name.find('='); eq != std::string::npos) {
    value = name.substr(eq + 1);
    name.resize(eq);
    used = 1;
  } else if (i + 1 >= args.size()) {
    return Err{ImpairmentError::BadValue, "--link-" + name + ": missing value"};
  } else {
    value = args[i + 1];
  }
  if (auto st = apply_link_flag(plan, name, value); !st.ok()) return st.error();
  return used;
}

std::string impairment_options_help() {
  return R"(Link impairment, per process (VALUE may start with tx: or rx: for one direction only):
  --link-delay-ms MS         fixed one-way delay
  --link-jitter-ms MS        plus a seeded uniform delay in [0, MS] (order kept)
  --link-loss P              fraction of packets lost, 0..1
  --link-burst N             mean loss-burst length in packets (Gilbert model; 1 = independent)
  --link-outage START_S:DURATION_S   nothing crosses the link in that window (repeatable)
  --link-duplicate P         probability that a packet is delivered twice
  --link-reorder P           probability that a packet is held back and overtaken
  --link-reorder-extra-ms MS how long a reordered packet is held back (default 40)
  --link-seed N              seed of the impairment's random numbers (default 1)
  --link-timeline FILE       settings that change over time ("TIME_S key=value ...")
)";
}

LinkFaults link_faults(const ImpairmentPlan& plan, std::array<ImpairmentModel, 2>& models) {
  LinkFaults f;
  for (const Direction d : {Direction::Tx, Direction::Rx}) {
    const auto i = static_cast<std::size_t>(d);
    if (!plan.active(d)) continue;
    models[i] = ImpairmentModel(plan, d, 0);
    f.model[i] = &models[i];
  }
  if (f.any()) f.description = describe(plan);
  return f;
}

std::string describe(const ImpairmentPlan& plan) {
  std::string s;
  char b[256];
  for (std::size_t d = 0; d < 2; ++d) {
    const auto& x = plan.base[d];
    std::snprintf(b, sizeof b,
                  "%s: delay %g ms, jitter %g ms, loss %g (burst %g), dup %g, reorder %g (+%g ms), "
                  "%zu outage(s); ",
                  d == 0 ? "tx" : "rx", x.delay_ms, x.jitter_ms, x.loss, x.burst, x.duplicate,
                  x.reorder, x.reorder_extra_ms, plan.outages[d].size());
    s += b;
  }
  std::snprintf(b, sizeof b, "%zu timeline entries, seed %llu", plan.timeline.size(),
                static_cast<unsigned long long>(plan.seed));
  s += b;
  return s;
}

}  // namespace vigil::wire
