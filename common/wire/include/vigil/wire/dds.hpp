// Thin RAII layer over the Cyclone DDS C API: owned handles, QoS per topic, non-blocking take
// into preallocated samples. Negative return codes become DdsError values (with dds_strretcode's
// text); nothing here calls DDS_FATAL or aborts on a recoverable error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>

#include <dds/dds.h>

#include "vigil/core/result.hpp"
#include "vigil/wire/security.hpp"

namespace vigil::wire {

/// Vigil's names for Cyclone's return codes (dds/ddsrt/retcode.h), plus configuration errors.
enum class DdsError : std::uint8_t {
  Error = 0,
  Unsupported,
  BadParameter,
  PreconditionNotMet,
  OutOfResources,
  NotEnabled,
  ImmutablePolicy,
  InconsistentPolicy,
  AlreadyDeleted,
  Timeout,
  NoData,
  IllegalOperation,
  NotAllowedBySecurity,
  Unknown,     ///< a return code this layer does not know
  ConfigFile,  ///< --dds-config file missing or unreadable
};
const char* to_string(DdsError e) noexcept;
/// Maps a negative Cyclone return code (0 and positive values map to Unknown).
DdsError from_retcode(dds_return_t rc) noexcept;

/// Real-time status of one call: no string, the text is Cyclone's static one.
struct [[nodiscard]] DdsStatus {
  dds_return_t rc = DDS_RETCODE_OK;
  [[nodiscard]] bool ok() const noexcept { return rc >= 0; }
  [[nodiscard]] DdsError error() const noexcept { return from_retcode(rc); }
  [[nodiscard]] const char* text() const noexcept { return dds_strretcode(rc); }
};

/// For set-up calls: "<what>: <dds_strretcode text>".
Error<DdsError> make_dds_error(const char* what, dds_return_t rc);

/// Owns one entity handle; dds_delete on destruction (which deletes its children too).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) noexcept : h_(h) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& o) noexcept : h_(std::exchange(o.h_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, 0);
    }
    return *this;
  }
  ~Entity() { reset(); }
  void reset() noexcept {
    if (h_ > 0) (void)dds_delete(h_);
    h_ = 0;
  }
  [[nodiscard]] dds_entity_t handle() const noexcept { return h_; }
  [[nodiscard]] bool valid() const noexcept { return h_ > 0; }

 private:
  dds_entity_t h_ = 0;
};

/// Where the Cyclone configuration comes from (in this order of precedence).
enum class DdsConfigSource : std::uint8_t { File = 0, Environment = 1, Loopback = 2 };
const char* to_string(DdsConfigSource s) noexcept;

struct DdsConfig {
  DdsConfigSource source = DdsConfigSource::Loopback;
  std::string origin;  ///< file name, "CYCLONEDDS_URI=...", or "built-in loopback"
  std::string xml;     ///< what dds_create_domain receives
};
/// --dds-config FILE (if not empty) > CYCLONEDDS_URI (if set) > the shipped loopback config.
[[nodiscard]] Result<DdsConfig, Error<DdsError>> resolve_config(const std::string& dds_config_file);
/// The shipped loopback configuration (common/wire/cyclonedds-loopback.xml), compiled in.
const char* loopback_config_xml() noexcept;

/// Delivery QoS of one topic (docs/link.md says why each topic has what it has).
struct TopicQos {
  bool reliable = false;
  int history_depth = 1;                      ///< keep last N (N >= 1)
  std::int64_t deadline_ns = 0;               ///< 0 = no deadline
  std::int64_t max_blocking_ns = 10'000'000;  ///< reliable writers: bound on a full history
};

/// The domain (with its configuration) and one participant in it. Participants of one process
/// on the same domain id share the domain (created once, deleted with its last participant);
/// they must ask for the same configuration.
class Participant {
 public:
  /// A participant with DDS Security as `security` says (disabled: a plain participant). A
  /// refusal by Cyclone's plugins comes back as an error naming the role and its files.
  [[nodiscard]] static Result<Participant, Error<DdsError>> create(std::uint32_t domain_id,
                                                                   const DdsConfig& config,
                                                                   const SecurityConfig& security);
  /// A plain participant without DDS Security (for tests and tools that must be one).
  [[nodiscard]] static Result<Participant, Error<DdsError>> create(std::uint32_t domain_id,
                                                                   const DdsConfig& config) {
    return create(domain_id, config, SecurityConfig{});
  }
  [[nodiscard]] bool secure() const noexcept { return secure_; }
  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_.handle(); }
  [[nodiscard]] std::uint32_t domain_id() const noexcept { return domain_id_; }
  /// Deletes the participant (and every reader, writer and listener under it: Cyclone waits
  /// for running listener callbacks to return), then the domain if this was its last user.
  void close() noexcept {
    participant_.reset();
    domain_.reset();
  }
  struct DomainHold;

 private:
  // Declaration order: the participant is deleted before the domain.
  std::shared_ptr<DomainHold> domain_;
  Entity participant_;
  std::uint32_t domain_id_ = 0;
  bool secure_ = false;
};

/// A topic of C sample type T (generated by idlc) with its descriptor.
class Topic {
 public:
  [[nodiscard]] static Result<Topic, Error<DdsError>> create(const Participant& p,
                                                             const dds_topic_descriptor_t* desc,
                                                             const char* name);
  [[nodiscard]] dds_entity_t handle() const noexcept { return e_.handle(); }
  [[nodiscard]] const char* name() const noexcept { return name_; }

 private:
  Entity e_;
  const char* name_ = "";
};

/// A listener for creating readers (Cyclone copies it into each), deleted with this object.
/// Every callback is set through dds_lset_*_arg, whose return code is checked.
class Listener {
 public:
  /// arg: what every callback receives.
  [[nodiscard]] static Result<Listener, Error<DdsError>> create(void* arg);
  [[nodiscard]] Status<Error<DdsError>> on_data_available(dds_on_data_available_fn fn);
  [[nodiscard]] Status<Error<DdsError>> on_subscription_matched(dds_on_subscription_matched_fn fn);
  [[nodiscard]] Status<Error<DdsError>> on_requested_deadline_missed(
      dds_on_requested_deadline_missed_fn fn);
  [[nodiscard]] const dds_listener_t* get() const noexcept { return l_.get(); }

 private:
  struct Delete {
    void operator()(dds_listener_t* l) const noexcept { dds_delete_listener(l); }
  };
  std::unique_ptr<dds_listener_t, Delete> l_;
  void* arg_ = nullptr;
};

/// A waitset on the participant with the given conditions attached (each with itself as its
/// attachment). Set-up only; the caller waits with dds_waitset_wait on handle().
[[nodiscard]] Result<Entity, Error<DdsError>> create_waitset(
    const Participant& p, std::initializer_list<dds_entity_t> conditions);

/// Writer of samples of C type T.
template <typename T>
class Writer {
 public:
  [[nodiscard]] static Result<Writer, Error<DdsError>> create(const Participant& p, const Topic& t,
                                                              const TopicQos& qos);
  /// Non-blocking for best-effort topics; reliable ones block at most qos.max_blocking_ns.
  DdsStatus write(const T& sample) noexcept { return DdsStatus{dds_write(e_.handle(), &sample)}; }
  [[nodiscard]] dds_entity_t handle() const noexcept { return e_.handle(); }
  /// Readers currently matched (discovery done).
  [[nodiscard]] int matched_readers() const noexcept;

 private:
  Entity e_;
};

/// Reader of samples of C type T; take() is non-blocking and fills caller-owned samples.
template <typename T>
class Reader {
 public:
  /// listener: optional (e.g. on_data_available, run on a Cyclone thread); copied by Cyclone.
  [[nodiscard]] static Result<Reader, Error<DdsError>> create(
      const Participant& p, const Topic& t, const TopicQos& qos,
      const dds_listener_t* listener = nullptr);
  /// Takes up to max samples into samples[0..) and infos[0..); returns how many (>= 0), or
  /// a negative code. Invalid samples (disposal, no-writer notifications) are included: check
  /// infos[i].valid_data. No heap: the types are fixed size, so Cyclone deserialises in place.
  DdsStatus take(T* samples, dds_sample_info_t* infos, std::size_t max) noexcept {
    constexpr std::size_t kBatch = 32;
    void* ptrs[kBatch];
    if (max > kBatch) max = kBatch;
    for (std::size_t i = 0; i < max; ++i) ptrs[i] = &samples[i];
    return DdsStatus{dds_take(e_.handle(), ptrs, infos, max, static_cast<std::uint32_t>(max))};
  }
  /// Takes whatever the reader holds, `max` samples at a time, and calls on_valid(sample, info)
  /// for each one with valid data. False when a take failed (what is left stays in the
  /// reader). Each batch ends when the reader is empty; its history depth bounds a batch.
  template <typename F>
  bool drain(T* samples, dds_sample_info_t* infos, std::size_t max, F&& on_valid) noexcept {
    for (;;) {
      const DdsStatus st = take(samples, infos, max);
      if (!st.ok()) return false;
      if (st.rc == 0) return true;
      for (int i = 0; i < st.rc; ++i) {
        if (infos[i].valid_data) on_valid(samples[i], infos[i]);
      }
    }
  }
  /// Total requested-deadline-missed count so far (0 when the topic has no deadline).
  [[nodiscard]] std::uint64_t deadline_missed_total() const noexcept;
  [[nodiscard]] int matched_writers() const noexcept;
  [[nodiscard]] dds_entity_t handle() const noexcept { return e_.handle(); }

 private:
  Entity e_;
};

namespace detail {
Result<dds_entity_t, Error<DdsError>> create_writer(const Participant& p, const Topic& t,
                                                    const TopicQos& qos);
Result<dds_entity_t, Error<DdsError>> create_reader(const Participant& p, const Topic& t,
                                                    const TopicQos& qos,
                                                    const dds_listener_t* listener);
int matched_readers(dds_entity_t writer) noexcept;
int matched_writers(dds_entity_t reader) noexcept;
std::uint64_t deadline_missed_total(dds_entity_t reader) noexcept;
}  // namespace detail

template <typename T>
Result<Writer<T>, Error<DdsError>> Writer<T>::create(const Participant& p, const Topic& t,
                                                     const TopicQos& qos) {
  auto h = detail::create_writer(p, t, qos);
  if (!h) return h.error();
  Writer w;
  w.e_ = Entity(*h);
  return w;
}
template <typename T>
int Writer<T>::matched_readers() const noexcept {
  return detail::matched_readers(e_.handle());
}
template <typename T>
Result<Reader<T>, Error<DdsError>> Reader<T>::create(const Participant& p, const Topic& t,
                                                     const TopicQos& qos,
                                                     const dds_listener_t* listener) {
  auto h = detail::create_reader(p, t, qos, listener);
  if (!h) return h.error();
  Reader r;
  r.e_ = Entity(*h);
  return r;
}
template <typename T>
std::uint64_t Reader<T>::deadline_missed_total() const noexcept {
  return detail::deadline_missed_total(e_.handle());
}
template <typename T>
int Reader<T>::matched_writers() const noexcept {
  return detail::matched_writers(e_.handle());
}

}  // namespace vigil::wire
