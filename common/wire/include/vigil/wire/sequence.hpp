// Sequence filtering per writer: newer samples pass, duplicates and stale ones are dropped,
// gaps are counted; a new writer (e.g. a restarted process) starts a new sequence.
#pragma once

#include <cstdint>

namespace vigil::wire {

enum class SeqVerdict : std::uint8_t { Accept = 0, Duplicate = 1, Stale = 2 };

class SequenceFilter {
 public:
  /// writer: the DDS publication handle of the sample (0 if unknown). gap (out): samples
  /// skipped before this accepted one. new_writer (out): true when this sample starts a writer.
  SeqVerdict check(std::uint64_t writer, std::uint32_t seq, std::uint32_t& gap, bool& new_writer) noexcept {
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
    gap = seq - last_ - 1;
    last_ = seq;
    return SeqVerdict::Accept;
  }
  [[nodiscard]] std::uint32_t last() const noexcept { return last_; }
  [[nodiscard]] bool have() const noexcept { return have_; }

 private:
  std::uint64_t writer_ = 0;
  std::uint32_t last_ = 0;
  bool have_ = false;
};

}  // namespace vigil::wire
