// Where Vigil's shipped data (the reference cell, the web page) is found at run time:
// <directory of the running executable>/../share/vigil, or $VIGIL_DATA_DIR. The build tree
// mirrors the install layout (build/bin, build/share/vigil), so both find it the same way
// (docs/install.md, "Data folder").
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "vigil/core/result.hpp"

namespace vigil::core {

enum class DataDirError : std::uint8_t {
  NoExecutable,  ///< /proc/self/exe cannot be read (no /proc) and VIGIL_DATA_DIR is unset
  Missing,       ///< the folder named by VIGIL_DATA_DIR or beside the executable does not exist
};

[[nodiscard]] constexpr const char* to_string(DataDirError e) noexcept {
  switch (e) {
    case DataDirError::NoExecutable:
      return "NoExecutable";
    case DataDirError::Missing:
      return "Missing";
  }
  return "Unknown";
}

/// The data folder a lookup would use, and where that choice came from.
struct DataDirCandidate {
  std::filesystem::path path;  ///< empty when neither the variable nor /proc/self/exe gives one
  std::string origin;          ///< "VIGIL_DATA_DIR" or "beside <executable>"
};

/// The candidate, unchecked: $VIGIL_DATA_DIR when set and not empty, else
/// <dir of /proc/self/exe>/../share/vigil (lexically normalised).
[[nodiscard]] inline DataDirCandidate data_dir_candidate() {
  if (const char* env = std::getenv("VIGIL_DATA_DIR"); env != nullptr && env[0] != '\0') {
    return {std::filesystem::path(env), "VIGIL_DATA_DIR"};
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {{}, "no /proc/self/exe"};
  return {(exe.parent_path() / ".." / "share" / "vigil").lexically_normal(),
          "beside " + exe.string()};
}

/// The data folder, checked to be a directory. The error names the folder, where it came
/// from and how to fix it.
[[nodiscard]] inline Result<std::filesystem::path, Error<DataDirError>> data_dir() {
  const DataDirCandidate c = data_dir_candidate();
  if (c.path.empty()) {
    return Error<DataDirError>{
        DataDirError::NoExecutable,
        "cannot locate Vigil's data folder: /proc/self/exe is unreadable; set VIGIL_DATA_DIR "
        "to <prefix>/share/vigil (docs/install.md)"};
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(c.path, ec)) {
    return Error<DataDirError>{
        DataDirError::Missing,
        "Vigil's data folder " + c.path.string() + " (" + c.origin +
            ") does not exist: install Vigil (cmake --install, ./vigil install), run it from "
            "its build tree, or set VIGIL_DATA_DIR to <prefix>/share/vigil (docs/install.md)"};
  }
  return c.path;
}

}  // namespace vigil::core
