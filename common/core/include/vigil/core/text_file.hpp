// The one reader of input files: regular files only, size checked before a byte is read.
// Directories, devices (/dev/zero, /dev/urandom), FIFOs and sockets are refused with a clear
// message instead of blocking or reading without end; the open is non-blocking so a FIFO
// with no writer cannot hang it. Every file reader of Vigil goes through read_text_file.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"

namespace vigil {

enum class FileError : std::uint8_t {
  NotFound,    ///< no such file, or it cannot be opened (permissions)
  NotRegular,  ///< a directory, device, FIFO or socket
  TooLarge,    ///< above the reader's ByteLimit
  ReadFailed,  ///< read(2) failed part-way
};

[[nodiscard]] constexpr const char* to_string(FileError e) noexcept {
  switch (e) {
    case FileError::NotFound:
      return "cannot open";
    case FileError::NotRegular:
      return "not a regular file";
    case FileError::TooLarge:
      return "too large";
    case FileError::ReadFailed:
      return "read failed";
  }
  return "unknown";
}

using FileErrorInfo = Error<FileError>;

namespace detail {

[[nodiscard]] inline const char* file_kind(mode_t m) noexcept {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

/// Closes a descriptor on every return path.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace detail

/// The whole content of a regular file of at most `limit.bytes` bytes. Messages start with
/// the path and name the limit: "x.yaml: 52428800 bytes, above kMaxParamsFileBytes = 1048576".
[[nodiscard]] inline Result<std::string, FileErrorInfo> read_text_file(
    const std::filesystem::path& file, const ByteLimit& limit) {
  const std::string name = file.string();
  detail::Fd f;
  f.fd = ::open(name.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (f.fd < 0) {
    const int open_errno = errno;
    struct stat st {};
    // A socket (ENXIO) or a device without a driver cannot be opened: say what it is.
    if (::stat(name.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
      return FileErrorInfo{FileError::NotRegular, name + ": is " + detail::file_kind(st.st_mode) +
                                                      ", expected a regular file"};
    }
    return FileErrorInfo{FileError::NotFound,
                         name + ": cannot open (" + std::strerror(open_errno) + ")"};
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    return FileErrorInfo{FileError::NotFound,
                         name + ": cannot stat (" + std::strerror(errno) + ")"};
  }
  if (!S_ISREG(st.st_mode)) {
    return FileErrorInfo{FileError::NotRegular, name + ": is " + detail::file_kind(st.st_mode) +
                                                    ", expected a regular file"};
  }
  const auto too_large = [&](std::uint64_t size) {
    return FileErrorInfo{FileError::TooLarge, name + ": " + std::to_string(size) +
                                                  " bytes, above " + limit.name + " = " +
                                                  std::to_string(limit.bytes) + " bytes"};
  };
  if (st.st_size < 0 || static_cast<std::uint64_t>(st.st_size) > limit.bytes) {
    return too_large(static_cast<std::uint64_t>(st.st_size));
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  // One byte more than the limit allows: a file that grew after fstat is still caught.
  while (true) {
    if (got == text.size()) {
      if (text.size() > limit.bytes) return too_large(text.size());
      text.resize(got + 4096 > limit.bytes + 1 ? limit.bytes + 1 : got + 4096);
      if (got == text.size()) return too_large(got);
    }
    const ssize_t n = ::read(f.fd, text.data() + got, text.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      return FileErrorInfo{FileError::ReadFailed,
                           name + ": read failed (" + std::strerror(errno) + ")"};
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > limit.bytes) return too_large(got);
  text.resize(got);
  return text;
}

}  // namespace vigil
