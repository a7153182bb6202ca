// data_dir(): <folder of the running executable>/../share/vigil, or $VIGIL_DATA_DIR; a folder
// that is missing is an error naming it and where it came from.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "vigil/core/data_dir.hpp"

namespace fs = std::filesystem;
using vigil::core::data_dir;
using vigil::core::data_dir_candidate;
using vigil::core::DataDirError;

namespace {

/// Restores VIGIL_DATA_DIR as it was.
class DataDirEnv : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* v = std::getenv("VIGIL_DATA_DIR");
    had_ = v != nullptr;
    if (had_) old_ = v;
    ::unsetenv("VIGIL_DATA_DIR");
  }
  void TearDown() override {
    if (had_)
      ::setenv("VIGIL_DATA_DIR", old_.c_str(), 1);
    else
      ::unsetenv("VIGIL_DATA_DIR");
  }

 private:
  bool had_ = false;
  std::string old_;
};

}  // namespace

TEST_F(DataDirEnv, BesideTheExecutable) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const auto c = data_dir_candidate();
  EXPECT_EQ(c.path, (exe.parent_path() / "../share/vigil").lexically_normal());
  EXPECT_EQ(c.origin, "beside " + exe.string());
  // The test binaries live in build/tests: the build tree's share/vigil is beside them too.
  auto d = data_dir();
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_TRUE(fs::exists(*d / "cell/reference/cell.urdf")) << *d;
}

TEST_F(DataDirEnv, EnvironmentOverrides) {
  const fs::path tmp = fs::temp_directory_path() / ("vigil-data-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  ::setenv("VIGIL_DATA_DIR", tmp.c_str(), 1);
  auto d = data_dir();
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(*d, tmp);
  EXPECT_EQ(data_dir_candidate().origin, "VIGIL_DATA_DIR");
  ::setenv("VIGIL_DATA_DIR", "", 1);  // empty: as if unset
  EXPECT_EQ(data_dir_candidate().origin.rfind("beside ", 0), 0u);
  fs::remove_all(tmp);
}

TEST_F(DataDirEnv, MissingFolderIsNamed) {
  ::setenv("VIGIL_DATA_DIR", "/nonexistent/vigil-data", 1);
  auto d = data_dir();
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, DataDirError::Missing);
  EXPECT_NE(d.error().message.find("/nonexistent/vigil-data (VIGIL_DATA_DIR) does not exist"),
            std::string::npos)
      << d.error().message;
  EXPECT_NE(d.error().message.find("docs/install.md"), std::string::npos);
  EXPECT_STREQ(to_string(DataDirError::Missing), "Missing");
  EXPECT_STREQ(to_string(DataDirError::NoExecutable), "NoExecutable");
}
