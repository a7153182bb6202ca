// Result<T, E>: a value or an error, without exceptions (iceoryx/expected habit).
#pragma once

#include <cstdlib>
#include <string>
#include <utility>
#include <variant>

namespace vigil {

/// Error with a code and a human-readable message naming file, line or field.
/// For non-real-time code (parsers, loaders); real-time code uses bare enums.
template <typename Code>
struct Error {
  Code code{};
  std::string message;
};

template <typename T, typename E>
class [[nodiscard]] Result {
 public:
  Result(T value)
      : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(E error)
      : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  /// Broken precondition (value of an error) aborts loudly.
  T& value() & {
    if (!ok()) std::abort();
    return std::get<0>(v_);
  }
  const T& value() const& {
    if (!ok()) std::abort();
    return std::get<0>(v_);
  }
  T&& value() && {
    if (!ok()) std::abort();
    return std::get<0>(std::move(v_));
  }
  const E& error() const& {
    if (ok()) std::abort();
    return std::get<1>(v_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, E> v_;
};

/// Result of an operation without a value.
template <typename E>
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(E error)
      : err_(std::move(error)), has_error_(true) {}  // NOLINT(google-explicit-constructor)
  [[nodiscard]] bool ok() const noexcept { return !has_error_; }
  explicit operator bool() const noexcept { return ok(); }
  const E& error() const& {
    if (ok()) std::abort();
    return err_;
  }

 private:
  E err_{};
  bool has_error_ = false;
};

}  // namespace vigil
