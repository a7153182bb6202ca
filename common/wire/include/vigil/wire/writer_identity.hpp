// Which DDS participant wrote a sample: publication handle -> participant handle and GUID,
// for the one-watchdog / one-controller binding of both link endpoints (docs/link.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <dds/dds.h>

namespace vigil::wire {

/// The participant behind a writer (publication handle), with its 16-byte GUID prefix+entity.
struct WriterIdentity {
  std::uint64_t writer = 0;       ///< publication instance handle
  std::uint64_t participant = 0;  ///< participant instance handle (0: unknown)
  std::array<std::uint8_t, 16> guid{};
};

/// A small cache in front of dds_get_matched_publication_data, which allocates: it runs once
/// per writer (on Cyclone's listener thread or at set-up), never on a real-time loop. The
/// oldest entry is replaced when full. One thread only.
template <std::size_t N>
class WriterIdentityCache {
 public:
  /// The participant that owns publication `writer` as `reader` matched it (0 when Cyclone no
  /// longer knows it); `guid` receives its GUID.
  std::uint64_t participant_of(dds_entity_t reader, std::uint64_t writer,
                               std::array<std::uint8_t, 16>& guid) noexcept {
    for (const auto& e : entries_) {
      if (e.writer == writer && e.participant != 0) {
        guid = e.guid;
        return e.participant;
      }
    }
    dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, writer);
    if (ep == nullptr) return 0;
    WriterIdentity e;
    e.writer = writer;
    e.participant = ep->participant_instance_handle;
    static_assert(sizeof(ep->participant_key.v) == 16, "a DDS GUID is 16 bytes");
    std::memcpy(e.guid.data(), ep->participant_key.v, e.guid.size());
    dds_builtintopic_free_endpoint(ep);
    entries_[next_++ % N] = e;
    guid = e.guid;
    return e.participant;
  }

 private:
  std::array<WriterIdentity, N> entries_{};
  std::size_t next_ = 0;
};

/// The last N distinct instance handles noted (intruders, writers that left): a fixed ring, the
/// oldest forgotten first. Handle 0 (none) is never held. No heap; one thread (or one lock).
template <std::size_t N>
class RecentHandles {
 public:
  [[nodiscard]] bool contains(std::uint64_t h) const noexcept {
    for (std::size_t i = 0; i < count_; ++i) {
      if (items_[i] == h) return true;
    }
    return false;
  }
  /// Notes h; false when it was already held (or is 0).
  bool insert(std::uint64_t h) noexcept {
    if (h == 0 || contains(h)) return false;
    items_[next_] = h;
    next_ = (next_ + 1) % N;
    if (count_ < N) ++count_;
    return true;
  }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }

 private:
  std::array<std::uint64_t, N> items_{};
  std::size_t count_ = 0, next_ = 0;
};

}  // namespace vigil::wire
