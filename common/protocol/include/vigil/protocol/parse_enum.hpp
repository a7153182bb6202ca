// Reading a protocol enum from text (files, traces, command lines) with an error that names
// where the text came from and lists the accepted words. Not for the real-time step.
#pragma once

#include <string>
#include <string_view>

#include "vigil/core/result.hpp"
#include "vigil/protocol/enum_names.hpp"

namespace vigil::protocol {

enum class ProtocolError : std::uint8_t {
  UnknownName = 1,  ///< text that is no word of the enum's name table
};
const char* to_string(ProtocolError e) noexcept;

/// The words of E's table, comma-separated ("off, waiting, ok, late, lost").
template <NamedEnum E>
std::string accepted_names() {
  std::string s;
  for (const auto& n : EnumTable<E>::kNames) {
    if (!s.empty()) s += ", ";
    s += n.name;
  }
  return s;
}

/// The value named `text`; an error "<where>: '<text>' is not a <what> (one of: ...)" otherwise.
/// `where` names the file, line, row or field the text came from.
template <NamedEnum E>
Result<E, Error<ProtocolError>> parse_enum(std::string_view text, std::string_view where) {
  if (const auto v = from_string<E>(text)) return *v;
  return Error<ProtocolError>{ProtocolError::UnknownName,
                              std::string(where) + ": '" + std::string(text) + "' is not a " +
                                  EnumTable<E>::kWhat + " (one of: " + accepted_names<E>() + ")"};
}

inline const char* to_string(ProtocolError e) noexcept {
  switch (e) {
    case ProtocolError::UnknownName:
      return "unknown_name";
  }
  return kInvalidName;
}

}  // namespace vigil::protocol
