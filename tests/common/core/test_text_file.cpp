// read_text_file: regular files only, bounded before reading; every refusal names the path.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "vigil/core/text_file.hpp"

namespace vigil {
namespace {

namespace fs = std::filesystem;

constexpr ByteLimit kSmall{16, "kTestLimit"};

fs::path temp(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("vigil_text_file_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

TEST(TextFile, ReadsARegularFileWhole) {
  const auto p = temp("ok.txt");
  std::ofstream(p) << "hello\nworld";
  auto r = read_text_file(p, kSmall);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(*r, "hello\nworld");
}

TEST(TextFile, EmptyFileIsEmptyText) {
  const auto p = temp("empty.txt");
  std::ofstream(p).flush();
  auto r = read_text_file(p, kSmall);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->empty());
}

TEST(TextFile, MissingFileNamesThePath) {
  auto r = read_text_file("/nonexistent/x.yaml", kSmall);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, FileError::NotFound);
  EXPECT_NE(r.error().message.find("/nonexistent/x.yaml: cannot open"), std::string::npos)
      << r.error().message;
}

TEST(TextFile, DirectoryIsRefused) {
  auto r = read_text_file(fs::temp_directory_path(), kSmall);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, FileError::NotRegular);
  EXPECT_NE(r.error().message.find("is a directory"), std::string::npos) << r.error().message;
}

TEST(TextFile, EndlessDevicesAreRefusedAtOnce) {
  for (const char* dev : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = read_text_file(dev, kMaxParamsFileBytes);
    ASSERT_FALSE(r.ok()) << dev;
    EXPECT_EQ(r.error().code, FileError::NotRegular) << dev;
    EXPECT_NE(r.error().message.find("character device"), std::string::npos) << r.error().message;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5)) << dev;
  }
}

TEST(TextFile, FifoWithoutWriterDoesNotBlock) {
  const auto p = temp("fifo");
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  auto r = read_text_file(p, kSmall);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, FileError::NotRegular);
  EXPECT_NE(r.error().message.find("FIFO"), std::string::npos) << r.error().message;
  fs::remove(p);
}

TEST(TextFile, SocketIsRefused) {
  const auto p = temp("sock");
  fs::remove(p);
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::snprintf(a.sun_path, sizeof a.sun_path, "%s", p.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  auto r = read_text_file(p, kSmall);
  ::close(fd);
  fs::remove(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, FileError::NotRegular);
}

TEST(TextFile, AboveTheLimitIsRefusedNamingIt) {
  const auto p = temp("big.txt");
  std::ofstream(p) << std::string(17, 'x');
  auto r = read_text_file(p, kSmall);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, FileError::TooLarge);
  EXPECT_NE(r.error().message.find("17 bytes, above kTestLimit = 16 bytes"), std::string::npos)
      << r.error().message;
  std::ofstream(p, std::ios::trunc) << std::string(16, 'x');
  EXPECT_TRUE(read_text_file(p, kSmall).ok());
}

}  // namespace
}  // namespace vigil
