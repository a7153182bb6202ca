// The live feed: vigil_state and vigil_diagnostics from the DDS domain, read-only.
#include "vigil/viewer/feed.hpp"

#include <array>

#include "vigil/wire/codec.hpp"
#include "vigil/wire/dds.hpp"

namespace vigil::viewer {

const char* to_string(ViewerError e) noexcept {
  switch (e) {
    case ViewerError::BadInput:
      return "bad_input";
    case ViewerError::Dds:
      return "dds";
    case ViewerError::Security:
      return "security";
    case ViewerError::Io:
      return "io";
    case ViewerError::NotFound:
      return "not_found";
    case ViewerError::Busy:
      return "busy";
  }
  return "invalid";
}

namespace {

/// A state waits this long for the watchdog's diagnostics of the same sample before it is
/// pushed without them (no watchdog running, or its sample was lost).
constexpr std::int64_t kDiagWaitNs = 12'000'000;

/// Takes what a reader holds; each sample that passes decode() goes to on_valid, the others
/// are counted in `rejected`. False when a take failed.
template <typename M, typename C, std::size_t N, typename F>
bool take_decoded(wire::Reader<C>& reader, std::array<C, N>& buf, std::uint64_t& rejected,
                  F&& on_valid) {
  std::array<dds_sample_info_t, N> infos{};
  return reader.drain(buf.data(), infos.data(), N, [&](const C& c, const dds_sample_info_t&) {
    M m;
    if (!wire::decode(c, m)) {
      ++rejected;
      return;
    }
    on_valid(m);
  });
}

class LiveFeed final : public Feed {
 public:
  LiveFeed(const cell::CellModel& cell) : witness_(cell) {}

  Status<Error<ViewerError>> open(const wire::LinkOptions& link, std::string& banner) {
    auto conf = wire::resolve_config(link.dds_config);
    if (!conf) return Error<ViewerError>{ViewerError::Dds, conf.error().message};
    auto sec = wire::resolve_security(link.security, wire::SecurityRole::Viewer);
    if (!sec)
      return Error<ViewerError>{ViewerError::Security, "DDS Security: " + sec.error().message};
    auto pp = wire::Participant::create(link.domain_id, *conf, *sec);
    if (!pp) return Error<ViewerError>{ViewerError::Dds, pp.error().message};
    participant_ = std::move(*pp);
    auto st = wire::Topic::create(participant_, &vigil_wire_RobotState_desc, wire::kStateTopic);
    if (!st) return Error<ViewerError>{ViewerError::Dds, st.error().message};
    state_topic_ = std::move(*st);
    auto dt =
        wire::Topic::create(participant_, &vigil_wire_Diagnostics_desc, wire::kDiagnosticsTopic);
    if (!dt) return Error<ViewerError>{ViewerError::Dds, dt.error().message};
    diag_topic_ = std::move(*dt);
    // Best effort like the writers; a few samples deep so that a late poll loses none.
    const wire::TopicQos qos{false, 8, 0};
    auto sr = wire::Reader<vigil_wire_RobotState>::create(participant_, state_topic_, qos);
    if (!sr) return Error<ViewerError>{ViewerError::Dds, sr.error().message};
    state_reader_ = std::move(*sr);
    auto dr = wire::Reader<vigil_wire_Diagnostics>::create(participant_, diag_topic_, qos);
    if (!dr) return Error<ViewerError>{ViewerError::Dds, dr.error().message};
    diag_reader_ = std::move(*dr);
    security_ = sec->enabled ? wire::security_summary(*sec) : std::string("insecure");
    banner = "domain " + std::to_string(link.domain_id) + ", DDS config: " + conf->origin + ", " +
             (sec->enabled ? wire::security_summary(*sec) : std::string(wire::insecure_warning()));
    return {};
  }

  void poll(std::int64_t now_ns, std::vector<std::string>& out) override {
    const bool s_ok = take_decoded<wire::RobotState>(state_reader_, state_buf_, rejected_states_,
                                                     [&](const wire::RobotState& s) {
                                                       if (have_pending_) flush(out, false);
                                                       pending_ = s;
                                                       have_pending_ = true;
                                                       pending_ns_ = now_ns;
                                                       ++states_;
                                                     });
    const bool d_ok = take_decoded<wire::Diagnostics>(diag_reader_, diag_buf_, rejected_diags_,
                                                      [&](const wire::Diagnostics& d) {
                                                        diag_ = d;
                                                        have_diag_ = true;
                                                        ++diags_seen_;
                                                      });
    if (!s_ok || !d_ok) ++take_errors_;
    if (have_pending_ &&
        ((have_diag_ && diag_.state_seq == pending_.seq) || now_ns - pending_ns_ > kDiagWaitNs)) {
      flush(out, true);
    }
  }

  [[nodiscard]] std::string latest() const override { return latest_; }
  Status<Error<ViewerError>> command(const nlohmann::json&, std::int64_t) override {
    return Error<ViewerError>{ViewerError::BadInput, "the live view takes no commands"};
  }
  [[nodiscard]] nlohmann::json status() const override {
    return {{"source", "live"},
            {"domain", participant_.domain_id()},
            {"security", security_},
            {"states", states_},
            {"diagnostics", diags_seen_},
            {"rejected_states", rejected_states_},
            {"rejected_diagnostics", rejected_diags_},
            {"take_errors", take_errors_},
            {"pushed", pushed_}};
  }

 private:
  void flush(std::vector<std::string>& out, bool) {
    nlohmann::json j = {{"type", "sample"}, {"source", "live"}, {"state", state_json(pending_)}};
    // Controller time since the first state this viewer saw (the chart's time axis).
    if (first_controller_ns_ < 0) first_controller_ns_ = pending_.controller_time_ns;
    j["state"]["time_s"] =
        static_cast<double>(pending_.controller_time_ns - first_controller_ns_) * 1e-9;
    j["diag"] = have_diag_ ? diag_json(diag_) : nlohmann::json(nullptr);
    j["diag_current"] = have_diag_ && diag_.state_seq == pending_.seq;
    j["witness"] = witness_.at(pending_.q_meas_rad);
    latest_ = j.dump();
    out.push_back(latest_);
    have_pending_ = false;
    ++pushed_;
  }

  // Declared first, destroyed last (deleting it deletes the readers and topics).
  wire::Participant participant_;
  wire::Topic state_topic_, diag_topic_;
  wire::Reader<vigil_wire_RobotState> state_reader_;
  wire::Reader<vigil_wire_Diagnostics> diag_reader_;
  std::array<vigil_wire_RobotState, 8> state_buf_{};
  std::array<vigil_wire_Diagnostics, 8> diag_buf_{};
  Witness witness_;
  wire::RobotState pending_{};
  bool have_pending_ = false;
  std::int64_t pending_ns_ = 0;
  std::int64_t first_controller_ns_ = -1;
  wire::Diagnostics diag_{};
  bool have_diag_ = false;
  std::string latest_ = R"({"have_state":false})";
  std::string security_;
  std::uint64_t states_ = 0, diags_seen_ = 0, rejected_states_ = 0, rejected_diags_ = 0,
                take_errors_ = 0, pushed_ = 0;
};

}  // namespace

Result<std::unique_ptr<Feed>, Error<ViewerError>> make_live_feed(const wire::LinkOptions& link,
                                                                 const cell::CellModel& cell,
                                                                 std::string& banner) {
  auto feed = std::make_unique<LiveFeed>(cell);
  if (auto st = feed->open(link, banner); !st) return st.error();
  return std::unique_ptr<Feed>(std::move(feed));
}

}  // namespace vigil::viewer
