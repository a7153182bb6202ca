// Size and nesting limits of YAML input, checked by an event pass before any node tree is built.
#pragma once

#include <string>

#include "vigil/config/reader.hpp"

namespace vigil::config {

/// Fails (OutOfRange, "origin:line:column: ...") when the text holds more than kMaxYamlNodes
/// nodes or nests deeper than kMaxYamlDepth, and (Syntax) on a YAML error. Linear in the text;
/// memory does not grow with the node count. Every YAML reader of Vigil calls it first.
[[nodiscard]] Status<ConfigErrorInfo> check_yaml_limits(const std::string& text,
                                                        const std::string& origin);

/// read_text_file(file, kMaxParamsFileBytes or `limit`) with its error turned into FileNotFound.
[[nodiscard]] ConfigResult<std::string> read_config_file(const std::filesystem::path& file);

}  // namespace vigil::config
