// The cell fingerprint: one SHA-256 over everything the watchdog's safety depends on (docs/cell.md,
// "Cell fingerprint"), computed the same way by vigil-controller, vigil-watchdog and the tools.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"

namespace vigil::cell {

inline constexpr std::size_t kFingerprintBytes = kCellFingerprintBytes;  ///< SHA-256

/// Why no fingerprint could be computed; the message names the file.
struct FingerprintError {
  std::string message;
};

struct CellFingerprint {
  std::array<std::uint8_t, kFingerprintBytes> sha256{};

  /// 64 lower-case hex digits.
  [[nodiscard]] std::string hex() const;
  /// The first 16 hex digits, for log lines (the reports carry the whole value).
  [[nodiscard]] std::string short_hex() const { return hex().substr(0, 16); }
  [[nodiscard]] bool empty() const noexcept;  ///< all zero: none computed / none published
  friend bool operator==(const CellFingerprint&, const CellFingerprint&) = default;
};

/// SHA-256 of a canonical text of: the kinematic tree (joint types, origins, axes, limits,
/// velocity limits), the joint names, tool link and table joint, the home pose, every
/// collision shape (kind, pose, dimensions, and for meshes the file's content, not its path),
/// the SRDF's disabled pairs, and the params file's safety sections (`controller`,
/// `heartbeat`, `native_obstacles`, `link`, `watchdog`) as parsed YAML (comments, layout and
/// flow/block style do not count; `planner`, `noise` and `controller.initial_joints_deg`, the
/// start pose, do not either). `params_file` empty or absent: hashed as "no params file".
/// Errors (unreadable mesh, unreadable or invalid YAML) name the file.
[[nodiscard]] Result<CellFingerprint, FingerprintError> cell_fingerprint(
    const CellModel& cell, const std::filesystem::path& params_file);

/// A fixed, NUL-terminated label of a cell folder for the wire: the absolute path, or its tail
/// ("...tail") when longer than the field.
[[nodiscard]] std::array<char, kCellLabelChars> cell_label(const std::filesystem::path& cell_dir);

/// Read back from a wire label (stops at the first NUL).
[[nodiscard]] std::string label_text(const std::array<char, kCellLabelChars>& label);

/// The text that is hashed (for tests and for diagnosing a mismatch: diff two of them).
[[nodiscard]] Result<std::string, FingerprintError> fingerprint_text(
    const CellModel& cell, const std::filesystem::path& params_file);

}  // namespace vigil::cell
