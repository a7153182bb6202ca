// FixedFifo<T, N>: a first-in first-out queue of fixed capacity for one thread (no heap, no
// locks; running out is a return value). SpscRing is its two-thread sibling in vigil::wire.
#pragma once

#include <array>
#include <cstddef>

namespace vigil {

template <typename T, std::size_t N>
class FixedFifo {
 public:
  /// False (and nothing stored) when full.
  [[nodiscard]] bool push(const T& v) noexcept {
    if (n_ == N) return false;
    a_[(h_ + n_++) % N] = v;
    return true;
  }
  /// False when empty.
  bool pop(T& v) noexcept {
    if (n_ == 0) return false;
    v = a_[h_];
    h_ = (h_ + 1) % N;
    --n_;
    return true;
  }
  /// The i-th oldest element (0: the one pop() returns next); precondition i < size().
  [[nodiscard]] const T& operator[](std::size_t i) const noexcept { return a_[(h_ + i) % N]; }
  /// Drops every element.
  void clear() noexcept { h_ = n_ = 0; }
  [[nodiscard]] bool empty() const noexcept { return n_ == 0; }
  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  static constexpr std::size_t capacity() noexcept { return N; }

 private:
  std::array<T, N> a_{};
  std::size_t h_ = 0, n_ = 0;
};

}  // namespace vigil
