// Where the tests find the source tree's data: VIGIL_SOURCE_DIR, set by ctest for every test
// (vigil_add_test), never a path compiled into a binary.
#pragma once

#include <cstdlib>
#include <filesystem>

namespace vigil::test {

/// The source folder from the environment. Unset (a test binary run by hand without it): a
/// relative path named for the missing variable, so every file a test opens fails by that name.
[[nodiscard]] inline std::filesystem::path source_dir() {
  const char* dir = std::getenv("VIGIL_SOURCE_DIR");
  return dir != nullptr && *dir != '\0' ? std::filesystem::path(dir)
                                        : std::filesystem::path("VIGIL_SOURCE_DIR-is-not-set");
}

}  // namespace vigil::test
