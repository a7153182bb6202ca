// Replays a fuzz target over files and folders (its corpus and saved crash reproducers), so
// the ordinary g++ build runs every target as a ctest test and a regression fails CI. An
// input that runs longer than VIGIL_FUZZ_INPUT_TIMEOUT_S (default 10) seconds is a failure.
#include <unistd.h>
#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

char g_current[4096] = "";

void on_alarm(int) {
  const char msg[] = "replay: input timed out (a hang): ";
  (void)!::write(2, msg, sizeof msg - 1);
  (void)!::write(2, g_current, std::strlen(g_current));
  (void)!::write(2, "\n", 1);
  std::_Exit(3);
}

void collect(const std::filesystem::path& p, std::vector<std::filesystem::path>& out) {
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(p, ec)) {
      if (e.is_regular_file(ec)) out.push_back(e.path());
    }
  } else if (std::filesystem::is_regular_file(p, ec)) {
    out.push_back(p);
  } else {
    std::fprintf(stderr, "replay: %s: no such file or folder\n", p.c_str());
    std::exit(2);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE|DIR...\n", argv[0]);
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) collect(argv[i], files);
  std::sort(files.begin(), files.end());
  const char* t = std::getenv("VIGIL_FUZZ_INPUT_TIMEOUT_S");
  const unsigned timeout_s =
      t != nullptr && std::atoi(t) > 0 ? static_cast<unsigned>(std::atoi(t)) : 10u;
  std::signal(SIGALRM, on_alarm);
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::snprintf(g_current, sizeof g_current, "%s", f.c_str());
    ::alarm(timeout_s);
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ::alarm(0);
  }
  std::printf("replay: %zu inputs, none crashed or hung\n", files.size());
  return 0;
}
