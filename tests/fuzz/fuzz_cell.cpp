// Fuzz target: URDF + SRDF loading. The input is a URDF, optionally followed by a line
// "<!--SRDF-->" and an SRDF; both are written to a scratch folder whose meshes/ links to
// the reference cell's meshes, so mesh references resolve as in a real cell folder.
#include <cstdint>
#include <system_error>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vigil;
  static const std::filesystem::path dir = [] {
    const auto d = fuzz::scratch_dir() / "cell";
    std::filesystem::create_directories(d);
    std::error_code ec;
    std::filesystem::create_directory_symlink(cell::reference_cell_dir() / "meshes", d / "meshes",
                                              ec);
    return d;
  }();
  const std::string in = fuzz::text(data, size);
  const std::string sep = "<!--SRDF-->";
  const auto at = in.find(sep);
  const std::filesystem::path urdf = dir / "cell.urdf";
  const std::filesystem::path srdf = dir / "cell.srdf";
  fuzz::write_file(urdf, in.substr(0, at));
  if (at == std::string::npos) {
    auto r = cell::load_cell(urdf, {});
    (void)r;
  } else {
    fuzz::write_file(srdf, in.substr(at + sep.size()));
    auto r = cell::load_cell(urdf, srdf);
    (void)r;
  }
  return 0;
}
