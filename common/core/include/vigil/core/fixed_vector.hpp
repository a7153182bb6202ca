// FixedVector<T, N>: a vector with inline storage; running out is a return value.
#pragma once

#include <array>
#include <cstddef>
#include <cstdlib>
#include <type_traits>

namespace vigil {

template <typename T, std::size_t Capacity>
class FixedVector {
  static_assert(std::is_default_constructible_v<T>, "FixedVector needs default-constructible T");

 public:
  using value_type = T;
  using iterator = T*;
  using const_iterator = const T*;

  /// Appends; false (and no change) when full.
  [[nodiscard]] bool push_back(const T& v) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    if (size_ >= Capacity) return false;
    data_[size_++] = v;
    return true;
  }
  void pop_back() noexcept {
    if (size_ == 0) std::abort();
    --size_;
  }
  void clear() noexcept { size_ = 0; }
  /// Shrinks or grows (new elements default-valued); false when n > Capacity.
  [[nodiscard]] bool resize(std::size_t n) noexcept {
    if (n > Capacity) return false;
    for (std::size_t i = size_; i < n; ++i) data_[i] = T{};
    size_ = n;
    return true;
  }
  /// Removes element i, keeping order.
  void erase(std::size_t i) noexcept {
    if (i >= size_) std::abort();
    for (std::size_t k = i + 1; k < size_; ++k) data_[k - 1] = data_[k];
    --size_;
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept { return Capacity; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == Capacity; }

  T& operator[](std::size_t i) noexcept {
    if (i >= size_) std::abort();
    return data_[i];
  }
  const T& operator[](std::size_t i) const noexcept {
    if (i >= size_) std::abort();
    return data_[i];
  }
  T& back() noexcept { return (*this)[size_ - 1]; }
  const T& back() const noexcept { return (*this)[size_ - 1]; }

  T* begin() noexcept { return data_.data(); }
  T* end() noexcept { return data_.data() + size_; }
  const T* begin() const noexcept { return data_.data(); }
  const T* end() const noexcept { return data_.data() + size_; }
  T* data() noexcept { return data_.data(); }
  const T* data() const noexcept { return data_.data(); }

 private:
  std::array<T, Capacity> data_{};
  std::size_t size_ = 0;
};

}  // namespace vigil
