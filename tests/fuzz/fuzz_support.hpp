// Shared by the fuzz targets: the reference cell loaded once, a private scratch folder.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "vigil/cell/cell_model.hpp"

namespace vigil::fuzz {

/// The input as text (it may hold NUL bytes; parsers must cope).
inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// The reference cell, loaded on first use; a failure to load it is a broken build.
inline const cell::CellModel& reference_cell() {
  static const cell::CellModel cell = [] {
    auto r = cell::load_cell(cell::reference_cell_dir());
    if (!r) {
      std::fprintf(stderr, "fuzz: cannot load the reference cell: %s\n", r.error().message.c_str());
      std::abort();
    }
    return std::move(r).value();
  }();
  return cell;
}

/// A folder of this process only (targets that must hand a parser a file write it here),
/// removed at exit.
inline const std::filesystem::path& scratch_dir() {
  struct Scratch {
    std::filesystem::path dir;
    Scratch()
        : dir(std::filesystem::temp_directory_path() /
              ("vigil-fuzz-" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(dir);
    }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Scratch scratch;
  return scratch.dir;
}

inline void write_file(const std::filesystem::path& p, const std::string& content) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

/// A property of a parser's result broke: abort so the fuzzer (or the replay test) reports it.
[[noreturn]] inline void property_failed(const char* what) {
  std::fprintf(stderr, "fuzz: property failed: %s\n", what);
  std::abort();
}

}  // namespace vigil::fuzz
