// One bounded reader for every file we are given. It refuses anything that is not a regular
// file (a directory, a device such as /dev/zero, a FIFO, a socket), checked on the opened
// descriptor so that a file swapped after the check is still caught, refuses files larger than
// the caller's limit (amr/files/limits.hpp), and reads at most limit + 1 bytes, so a file that
// grows, or reports size 0 (procfs), cannot make it allocate more.
//
// A library of its own, with no dependencies: params, launch, maps, robot_model, camera_io and
// simulation all read files and must not depend on each other or on transports (amr_io) for it.
// Errors are values (Result, as amr_io's factories), and callers turn them into their own
// typed errors with the file's role in the message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace amr::files {

enum class ReadErrorKind : std::uint8_t {
  kNotFound,    // no such file (or a path component is not a directory)
  kNotRegular,  // a directory, device, FIFO or socket
  kTooLarge,    // larger than the limit (by its size, or by what could be read)
  kOpenFailed,  // permission denied and other open()/stat() errors; see err
  kReadFailed,  // read() failed; see err
};

struct ReadError {
  ReadErrorKind kind = ReadErrorKind::kReadFailed;
  std::string path;
  // Completes "<role> '<path>' ...": "does not exist", "is a character device, not a regular
  // file", "is 2097152 bytes, more than the limit of 1 MiB", "cannot be opened: Permission
  // denied".
  std::string reason;
  int err = 0;  // errno for kOpenFailed / kReadFailed, else 0

  // "<role> '<path>' <reason>", e.g. "parameter file '/dev/zero' is a character device, not a
  // regular file".
  std::string message(std::string_view role) const;
};

// Value or ReadError (C++20 has no std::expected).
template <class T>
class ReadResult {
 public:
  ReadResult(T value) : v_(std::move(value)) {}          // NOLINT: implicit by design
  ReadResult(ReadError error) : v_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  // Misuse (value() on an error, error() on a value) throws std::logic_error.
  T& value() & { return std::get<0>(checked()); }
  const T& value() const& { return std::get<0>(checked()); }
  T&& value() && { return std::get<0>(std::move(checked())); }
  const ReadError& error() const {
    if (ok()) throw std::logic_error("amr::files::ReadResult::error() on a value");
    return std::get<1>(v_);
  }

 private:
  std::variant<T, ReadError>& checked() {
    if (!ok())
      throw std::logic_error("amr::files::ReadResult::value() on error: " + error().reason);
    return v_;
  }
  const std::variant<T, ReadError>& checked() const {
    if (!ok())
      throw std::logic_error("amr::files::ReadResult::value() on error: " + error().reason);
    return v_;
  }

  std::variant<T, ReadError> v_;
};

// The whole content of a regular file of at most max_bytes bytes.
ReadResult<std::string> readTextFile(const std::filesystem::path& path, std::uint64_t max_bytes);
ReadResult<std::vector<std::uint8_t>> readFileBytes(const std::filesystem::path& path,
                                                    std::uint64_t max_bytes);

// "1 MiB", "64 KiB", or "1000 bytes": limits in messages.
std::string formatByteCount(std::uint64_t bytes);

}  // namespace amr::files
