// RAII over the Cyclone C API: error mapping, configuration resolution, entity creation.
#include "vigil/wire/dds.hpp"

#include "vigil/core/text_file.hpp"

#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "vigil_loopback_config.hpp"

namespace vigil::wire {

const char* to_string(DdsError e) noexcept {
  switch (e) {
    case DdsError::Error:
      return "error";
    case DdsError::Unsupported:
      return "unsupported";
    case DdsError::BadParameter:
      return "bad_parameter";
    case DdsError::PreconditionNotMet:
      return "precondition_not_met";
    case DdsError::OutOfResources:
      return "out_of_resources";
    case DdsError::NotEnabled:
      return "not_enabled";
    case DdsError::ImmutablePolicy:
      return "immutable_policy";
    case DdsError::InconsistentPolicy:
      return "inconsistent_policy";
    case DdsError::AlreadyDeleted:
      return "already_deleted";
    case DdsError::Timeout:
      return "timeout";
    case DdsError::NoData:
      return "no_data";
    case DdsError::IllegalOperation:
      return "illegal_operation";
    case DdsError::NotAllowedBySecurity:
      return "not_allowed_by_security";
    case DdsError::Unknown:
      return "unknown";
    case DdsError::ConfigFile:
      return "config_file";
  }
  return "invalid";
}

DdsError from_retcode(dds_return_t rc) noexcept {
  switch (rc) {
    case DDS_RETCODE_ERROR:
      return DdsError::Error;
    case DDS_RETCODE_UNSUPPORTED:
      return DdsError::Unsupported;
    case DDS_RETCODE_BAD_PARAMETER:
      return DdsError::BadParameter;
    case DDS_RETCODE_PRECONDITION_NOT_MET:
      return DdsError::PreconditionNotMet;
    case DDS_RETCODE_OUT_OF_RESOURCES:
      return DdsError::OutOfResources;
    case DDS_RETCODE_NOT_ENABLED:
      return DdsError::NotEnabled;
    case DDS_RETCODE_IMMUTABLE_POLICY:
      return DdsError::ImmutablePolicy;
    case DDS_RETCODE_INCONSISTENT_POLICY:
      return DdsError::InconsistentPolicy;
    case DDS_RETCODE_ALREADY_DELETED:
      return DdsError::AlreadyDeleted;
    case DDS_RETCODE_TIMEOUT:
      return DdsError::Timeout;
    case DDS_RETCODE_NO_DATA:
      return DdsError::NoData;
    case DDS_RETCODE_ILLEGAL_OPERATION:
      return DdsError::IllegalOperation;
    case DDS_RETCODE_NOT_ALLOWED_BY_SECURITY:
      return DdsError::NotAllowedBySecurity;
    default:
      return DdsError::Unknown;
  }
}

Error<DdsError> make_dds_error(const char* what, dds_return_t rc) {
  return {from_retcode(rc), std::string(what) + ": " + dds_strretcode(rc)};
}

const char* to_string(DdsConfigSource s) noexcept {
  switch (s) {
    case DdsConfigSource::File:
      return "file";
    case DdsConfigSource::Environment:
      return "environment";
    case DdsConfigSource::Loopback:
      return "loopback";
  }
  return "invalid";
}

const char* loopback_config_xml() noexcept { return detail::kLoopbackConfigXml; }

Result<DdsConfig, Error<DdsError>> resolve_config(const std::string& dds_config_file) {
  if (!dds_config_file.empty()) {
    auto text = read_text_file(dds_config_file, kMaxDdsConfigFileBytes);
    if (!text)
      return Error<DdsError>{DdsError::ConfigFile,
                             "DDS configuration file " + text.error().message};
    std::string xml = std::move(text).value();
    if (xml.find("<CycloneDDS") == std::string::npos) {
      return Error<DdsError>{
          DdsError::ConfigFile,
          dds_config_file + ": not a Cyclone DDS configuration (no <CycloneDDS> element)"};
    }
    return DdsConfig{DdsConfigSource::File, dds_config_file, std::move(xml)};
  }
  if (const char* env = std::getenv("CYCLONEDDS_URI"); env != nullptr && env[0] != '\0') {
    return DdsConfig{DdsConfigSource::Environment, std::string("CYCLONEDDS_URI=") + env, env};
  }
  return DdsConfig{DdsConfigSource::Loopback,
                   "built-in loopback (common/wire/cyclonedds-loopback.xml)",
                   loopback_config_xml()};
}

struct Participant::DomainHold {
  Entity domain;
  std::string xml;
  std::string origin;
};

namespace {
std::mutex g_domains_mutex;
std::map<std::uint32_t, std::weak_ptr<Participant::DomainHold>> g_domains;
}  // namespace

Result<Participant, Error<DdsError>> Participant::create(std::uint32_t domain_id,
                                                         const DdsConfig& config,
                                                         const SecurityConfig& security) {
  if (domain_id > 230) {
    return Error<DdsError>{DdsError::BadParameter, "domain id " + std::to_string(domain_id) +
                                                       " out of range 0..230 (UDP port numbers)"};
  }
  Participant p;
  p.domain_id_ = domain_id;
  {
    const std::lock_guard<std::mutex> lock(g_domains_mutex);
    auto& slot = g_domains[domain_id];
    p.domain_ = slot.lock();
    if (p.domain_ && p.domain_->xml != config.xml) {
      return Error<DdsError>{DdsError::PreconditionNotMet,
                             "creating DDS domain " + std::to_string(domain_id) + " with " +
                                 config.origin + ": already created in this process with " +
                                 p.domain_->origin};
    }
    if (!p.domain_) {
      const dds_entity_t d = dds_create_domain(domain_id, config.xml.c_str());
      if (d < 0) {
        return Error<DdsError>{from_retcode(d), "creating DDS domain " + std::to_string(domain_id) +
                                                    " with " + config.origin + ": " +
                                                    dds_strretcode(d)};
      }
      p.domain_ = std::make_shared<DomainHold>(DomainHold{Entity(d), config.xml, config.origin});
      slot = p.domain_;
    }
  }
  dds_qos_t* qos = dds_create_qos();
  apply_security_qos(security, qos);
  const dds_entity_t pp = dds_create_participant(domain_id, qos, nullptr);
  dds_delete_qos(qos);
  if (pp < 0 && security.enabled) {
    // Cyclone says only "error" here; its log (stderr) has the plugin's reason.
    return Error<DdsError>{DdsError::NotAllowedBySecurity,
                           std::string("creating DDS participant with DDS Security (role ") +
                               to_string(security.role) +
                               "): Cyclone's security plugins refused it (" + dds_strretcode(pp) +
                               "; their reason is "
                               "in the Cyclone log above). Files: identity " +
                               security.certificate + ", key " + security.private_key +
                               ", identity CA " + security.identity_ca + ", permissions " +
                               security.permissions + ", governance " + security.governance +
                               ", permissions CA " + security.permissions_ca};
  }
  if (pp < 0) return make_dds_error("creating DDS participant", pp);
  p.participant_ = Entity(pp);
  p.secure_ = security.enabled;
  return p;
}

Result<Topic, Error<DdsError>> Topic::create(const Participant& p,
                                             const dds_topic_descriptor_t* desc, const char* name) {
  const dds_entity_t t = dds_create_topic(p.handle(), desc, name, nullptr, nullptr);
  if (t < 0) return make_dds_error((std::string("creating topic ") + name).c_str(), t);
  Topic topic;
  topic.e_ = Entity(t);
  topic.name_ = name;
  return topic;
}

Result<Listener, Error<DdsError>> Listener::create(void* arg) {
  Listener l;
  l.l_.reset(dds_create_listener(arg));
  if (!l.l_) return Error<DdsError>{DdsError::OutOfResources, "creating DDS listener: no memory"};
  l.arg_ = arg;
  return l;
}

namespace {
Status<Error<DdsError>> listener_set(const char* what, dds_return_t rc) {
  if (rc < 0) return make_dds_error((std::string("setting listener callback ") + what).c_str(), rc);
  return {};
}
}  // namespace

Status<Error<DdsError>> Listener::on_data_available(dds_on_data_available_fn fn) {
  return listener_set("data_available", dds_lset_data_available_arg(l_.get(), fn, arg_, true));
}
Status<Error<DdsError>> Listener::on_subscription_matched(dds_on_subscription_matched_fn fn) {
  return listener_set("subscription_matched",
                      dds_lset_subscription_matched_arg(l_.get(), fn, arg_, true));
}
Status<Error<DdsError>> Listener::on_requested_deadline_missed(
    dds_on_requested_deadline_missed_fn fn) {
  return listener_set("requested_deadline_missed",
                      dds_lset_requested_deadline_missed_arg(l_.get(), fn, arg_, true));
}

Result<Entity, Error<DdsError>> create_waitset(const Participant& p,
                                               std::initializer_list<dds_entity_t> conditions) {
  const dds_entity_t ws = dds_create_waitset(p.handle());
  if (ws < 0) return make_dds_error("creating waitset", ws);
  Entity waitset(ws);
  for (const dds_entity_t c : conditions) {
    const dds_return_t rc = dds_waitset_attach(ws, c, c);
    if (rc < 0) return make_dds_error("attaching a condition to the waitset", rc);
  }
  return waitset;
}

namespace {

/// Owns a dds_qos_t for the duration of a create call.
class Qos {
 public:
  explicit Qos(const TopicQos& q) : qos_(dds_create_qos()) {
    if (q.reliable) {
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, q.max_blocking_ns);
    } else {
      dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
    }
    dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, q.history_depth);
    dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
    dds_qset_latency_budget(qos_, 0);
    if (q.deadline_ns > 0) dds_qset_deadline(qos_, q.deadline_ns);
  }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  ~Qos() { dds_delete_qos(qos_); }
  [[nodiscard]] const dds_qos_t* get() const noexcept { return qos_; }

 private:
  dds_qos_t* qos_;
};

std::string what(const char* verb, const Topic& t) {
  return std::string(verb) + " on topic " + t.name();
}

}  // namespace

namespace detail {

Result<dds_entity_t, Error<DdsError>> create_writer(const Participant& p, const Topic& t,
                                                    const TopicQos& qos) {
  if (qos.history_depth < 1)
    return Error<DdsError>{DdsError::BadParameter, what("history depth < 1 for writer", t)};
  const Qos q(qos);
  const dds_entity_t w = dds_create_writer(p.handle(), t.handle(), q.get(), nullptr);
  if (w < 0) return make_dds_error(what("creating writer", t).c_str(), w);
  return w;
}

Result<dds_entity_t, Error<DdsError>> create_reader(const Participant& p, const Topic& t,
                                                    const TopicQos& qos,
                                                    const dds_listener_t* listener) {
  if (qos.history_depth < 1)
    return Error<DdsError>{DdsError::BadParameter, what("history depth < 1 for reader", t)};
  const Qos q(qos);
  const dds_entity_t r = dds_create_reader(p.handle(), t.handle(), q.get(), listener);
  if (r < 0) return make_dds_error(what("creating reader", t).c_str(), r);
  return r;
}

int matched_readers(dds_entity_t writer) noexcept {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer, &st) < 0) return -1;
  return static_cast<int>(st.current_count);
}

int matched_writers(dds_entity_t reader) noexcept {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(reader, &st) < 0) return -1;
  return static_cast<int>(st.current_count);
}

std::uint64_t deadline_missed_total(dds_entity_t reader) noexcept {
  dds_requested_deadline_missed_status_t st{};
  if (dds_get_requested_deadline_missed_status(reader, &st) < 0) return 0;
  return st.total_count;
}

}  // namespace detail
}  // namespace vigil::wire
