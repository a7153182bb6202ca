// One name table per protocol enum: to_string, from_string and from_raw all read it.
// Real-time safe: constexpr, noexcept, no heap (the firmware and the step code use it).
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <type_traits>

namespace vigil::protocol {

/// One row of a name table: the value and its word (lower case, snake_case).
template <typename E>
struct EnumName {
  E value;
  const char* name;
};

/// Specialised once per enum, beside the enum: `kWhat` names the enum in error messages and
/// `kNames` lists every value in numbering order (0, 1, 2, ...: checked at compile time).
template <typename E>
struct EnumTable;

template <typename E>
concept NamedEnum = std::is_enum_v<E> && requires {
  { EnumTable<E>::kWhat } -> std::convertible_to<const char*>;
  EnumTable<E>::kNames.size();
};

/// The text of a value outside its table (only a cast can make one).
inline constexpr const char* kInvalidName = "invalid";

/// True when the table lists the values 0..N-1 in order, so that a raw number below N is a
/// valid value and the table can be indexed by it.
template <NamedEnum E>
constexpr bool numbered_in_order() noexcept {
  std::size_t i = 0;
  for (const auto& n : EnumTable<E>::kNames) {
    if (static_cast<std::size_t>(n.value) != i++) return false;
  }
  return true;
}

/// Number of values of E.
template <NamedEnum E>
inline constexpr std::size_t kEnumCount = EnumTable<E>::kNames.size();

/// The word for v; kInvalidName for a value outside the table.
template <NamedEnum E>
constexpr const char* to_string(E v) noexcept {
  static_assert(numbered_in_order<E>(), "EnumTable<E>::kNames must list 0, 1, 2, ... in order");
  const auto i = static_cast<std::size_t>(v);
  return i < kEnumCount<E> ? EnumTable<E>::kNames[i].name : kInvalidName;
}

/// The value whose word is `text` (exact, case-sensitive); nullopt for any other text.
/// parse_enum() (vigil/protocol/parse_enum.hpp) gives the error message for files.
template <NamedEnum E>
constexpr std::optional<E> from_string(std::string_view text) noexcept {
  for (const auto& n : EnumTable<E>::kNames) {
    if (text == n.name) return n.value;
  }
  return std::nullopt;
}

/// The value numbered `raw` on the wire; nullopt for a number outside the table.
template <NamedEnum E>
constexpr std::optional<E> from_raw(std::uint64_t raw) noexcept {
  static_assert(numbered_in_order<E>(), "EnumTable<E>::kNames must list 0, 1, 2, ... in order");
  if (raw >= kEnumCount<E>) return std::nullopt;
  return EnumTable<E>::kNames[static_cast<std::size_t>(raw)].value;
}

/// The wire number of v.
template <NamedEnum E>
constexpr std::uint8_t to_raw(E v) noexcept {
  return static_cast<std::uint8_t>(v);
}

}  // namespace vigil::protocol
