// Sequence filtering per writer: newer samples pass, duplicates and stale ones are dropped,
// gaps are counted, implausible jumps rejected; a new writer (e.g. a restarted process) starts a
// new sequence.
#pragma once

#include <cstdint>

#include "vigil/core/limits.hpp"

namespace vigil::wire {

enum class SeqVerdict : std::uint8_t { Accept = 0, Duplicate = 1, Stale = 2, Jump = 3 };

class SequenceFilter {
 public:
  /// writer: the DDS publication handle of the sample (0 if unknown). gap (out): samples
  /// skipped before this accepted one. new_writer (out): true when this sample starts a writer.
  SeqVerdict check(std::uint64_t writer, std::uint32_t seq, std::uint32_t& gap,
                   bool& new_writer) noexcept {
    gap = 0;
    new_writer = false;
    if (!have_ || writer != writer_) {
      new_writer = have_;
      have_ = true;
      writer_ = writer;
      last_ = seq;
      return SeqVerdict::Accept;
    }
    if (seq == last_) return SeqVerdict::Duplicate;
    if (seq < last_) return SeqVerdict::Stale;
    // Implausible step (e.g. a forged 0xFFFFFFFE): rejected, the last good one stays.
    if (seq - last_ > kMaxSequenceStep) return SeqVerdict::Jump;
    gap = seq - last_ - 1;
    last_ = seq;
    return SeqVerdict::Accept;
  }
  [[nodiscard]] std::uint32_t last() const noexcept { return last_; }
  [[nodiscard]] bool have() const noexcept { return have_; }
  /// Forgets the writer: the next sample starts a new sequence (a new binding).
  void reset() noexcept { have_ = false; }

 private:
  std::uint64_t writer_ = 0;
  std::uint32_t last_ = 0;
  bool have_ = false;
};

}  // namespace vigil::wire
