#include "amr/files/read_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

namespace amr::files {

namespace {

constexpr std::size_t kChunkBytes = 64 * 1024;

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string typeName(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

ReadError notRegular(const std::filesystem::path& path, mode_t mode) {
  const std::string type = typeName(mode);
  std::string reason = type == "not a regular file" ? "is not a regular file"
                                                    : "is " + type + ", not a regular file";
  return {ReadErrorKind::kNotRegular, path.string(), std::move(reason), 0};
}

ReadError systemError(const std::filesystem::path& path, int err, const char* what) {
  if (err == ENOENT || err == ENOTDIR) {
    return {ReadErrorKind::kNotFound, path.string(), "does not exist", 0};
  }
  return {ReadErrorKind::kOpenFailed, path.string(), std::string(what) + ": " + std::strerror(err),
          err};
}

ReadError tooLarge(const std::filesystem::path& path, std::uint64_t size, std::uint64_t limit) {
  return {ReadErrorKind::kTooLarge, path.string(),
          "is " + std::to_string(size) + " bytes, more than the limit of " + formatByteCount(limit),
          0};
}

template <class Buffer>
ReadResult<Buffer> readBounded(const std::filesystem::path& path, std::uint64_t max_bytes) {
  // The path is checked before open(): opening a FIFO would block, and opening a device can
  // have effects (a tty, a tape). The descriptor is checked again below.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return systemError(path, errno, "cannot be read");
  if (!S_ISREG(st.st_mode)) return notRegular(path, st.st_mode);

  // O_NONBLOCK: if the path became a FIFO since stat(), open() must not wait for a writer.
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
  if (fd.get() < 0) return systemError(path, errno, "cannot be opened");
  if (::fstat(fd.get(), &st) != 0) return systemError(path, errno, "cannot be read");
  if (!S_ISREG(st.st_mode)) return notRegular(path, st.st_mode);
  const auto size = static_cast<std::uint64_t>(std::max<off_t>(st.st_size, 0));
  if (size > max_bytes) return tooLarge(path, size, max_bytes);

  // Read up to limit + 1 bytes: one byte more tells a file that grew, or a procfs file that
  // reports size 0, from one at the limit.
  const std::uint64_t cap =
      max_bytes >= std::numeric_limits<std::size_t>::max() - 1 ? max_bytes : max_bytes + 1;
  Buffer buffer;
  buffer.reserve(static_cast<std::size_t>(std::min(size + 1, cap)));
  std::uint64_t total = 0;
  while (total < cap) {
    const std::size_t want =
        static_cast<std::size_t>(std::min<std::uint64_t>(kChunkBytes, cap - total));
    buffer.resize(static_cast<std::size_t>(total) + want);
    const ssize_t n = ::read(fd.get(), buffer.data() + total, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      return ReadError{ReadErrorKind::kReadFailed, path.string(),
                       std::string("cannot be read: ") + std::strerror(err), err};
    }
    if (n == 0) break;
    total += static_cast<std::uint64_t>(n);
  }
  buffer.resize(static_cast<std::size_t>(total));
  if (total > max_bytes) {
    return ReadError{ReadErrorKind::kTooLarge, path.string(),
                     "has more than the limit of " + formatByteCount(max_bytes), 0};
  }
  return buffer;
}

}  // namespace

std::string ReadError::message(std::string_view role) const {
  return std::string(role) + " '" + path + "' " + reason;
}

ReadResult<std::string> readTextFile(const std::filesystem::path& path, std::uint64_t max_bytes) {
  return readBounded<std::string>(path, max_bytes);
}

ReadResult<std::vector<std::uint8_t>> readFileBytes(const std::filesystem::path& path,
                                                    std::uint64_t max_bytes) {
  return readBounded<std::vector<std::uint8_t>>(path, max_bytes);
}

std::string formatByteCount(std::uint64_t bytes) {
  constexpr std::uint64_t kKiB = 1024;
  constexpr std::uint64_t kMiB = 1024 * kKiB;
  constexpr std::uint64_t kGiB = 1024 * kMiB;
  if (bytes >= kGiB && bytes % kGiB == 0) return std::to_string(bytes / kGiB) + " GiB";
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  if (bytes >= kKiB && bytes % kKiB == 0) return std::to_string(bytes / kKiB) + " KiB";
  return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
}

}  // namespace amr::files
