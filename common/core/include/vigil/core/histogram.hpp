// Fixed-memory latency histogram: record in O(1) from a real-time loop, percentiles later.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace vigil {

/// Buckets of 1 us up to 1 ms, then 10 us up to 100 ms, then 1 ms up to 10 s; beyond
/// that the last bucket. Percentiles are the bucket's upper edge (conservative).
class LatencyHistogram {
 public:
  void record_ns(std::int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    ++buckets_[bucket(ns)];
    ++count_;
    if (ns > max_ns_) max_ns_ = ns;
    if (ns < min_ns_) min_ns_ = ns;
    sum_ns_ += static_cast<double>(ns);
  }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return count_ ? max_ns_ : 0; }
  [[nodiscard]] std::int64_t min_ns() const noexcept { return count_ ? min_ns_ : 0; }
  [[nodiscard]] double mean_ns() const noexcept {
    return count_ ? sum_ns_ / static_cast<double>(count_) : 0.0;
  }
  /// q in [0, 1]; returns 0 when empty. Never above the recorded maximum.
  [[nodiscard]] std::int64_t percentile_ns(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBuckets; ++i) {
      seen += buckets_[i];
      if (seen >= rank) {
        const std::int64_t edge = upper_edge(i);
        return edge < max_ns_ ? edge : max_ns_;
      }
    }
    return max_ns_;
  }
  void reset() noexcept { *this = LatencyHistogram{}; }

 private:
  static constexpr std::size_t kFine = 1000;    // 1 us buckets to 1 ms
  static constexpr std::size_t kMid = 9900;     // 10 us buckets to 100 ms
  static constexpr std::size_t kCoarse = 9900;  // 1 ms buckets to 10 s
  static constexpr std::size_t kBuckets = kFine + kMid + kCoarse + 1;

  static std::size_t bucket(std::int64_t ns) noexcept {
    if (ns < 1'000'000) return static_cast<std::size_t>(ns / 1000);
    if (ns < 100'000'000) return kFine + static_cast<std::size_t>((ns - 1'000'000) / 10'000);
    if (ns < 10'000'000'000)
      return kFine + kMid + static_cast<std::size_t>((ns - 100'000'000) / 1'000'000);
    return kBuckets - 1;
  }
  static std::int64_t upper_edge(std::size_t i) noexcept {
    if (i < kFine) return static_cast<std::int64_t>(i + 1) * 1000;
    if (i < kFine + kMid) return 1'000'000 + static_cast<std::int64_t>(i - kFine + 1) * 10'000;
    if (i < kBuckets - 1)
      return 100'000'000 + static_cast<std::int64_t>(i - kFine - kMid + 1) * 1'000'000;
    return std::numeric_limits<std::int64_t>::max();
  }

  std::array<std::uint32_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = std::numeric_limits<std::int64_t>::max();
  double sum_ns_ = 0.0;
};

}  // namespace vigil
