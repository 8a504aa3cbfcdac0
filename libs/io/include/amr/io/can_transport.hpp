#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <linux/can.h>
#include <sys/types.h>

#include "amr/io/io_error.hpp"
#include "amr/io/unique_fd.hpp"

namespace amr::io {

// Running totals; never reset by the transport.
struct CanCounters {
  std::uint64_t frames_rx = 0;     // valid data/RTR frames returned by read()
  std::uint64_t frames_tx = 0;     // frames accepted by the kernel
  std::uint64_t malformed = 0;     // packets dropped: size != 16 bytes or dlc > 8
  std::uint64_t filtered = 0;      // frames dropped by the software filter (Unix transport)
  std::uint64_t errors = 0;        // failed system calls other than EAGAIN/EINTR
  std::uint64_t error_frames = 0;  // received frames with CAN_ERR_FLAG (bus-off included)
  std::uint64_t bus_off = 0;       // received error frames with CAN_ERR_BUSOFF
  std::uint64_t tx_busy = 0;       // frames dropped because the transmit queue was full
};

struct CanReadResult {
  IoStatus status = IoStatus::Timeout;  // Ok, Timeout, ErrorFrame, BusOff, LinkDown or Error
  std::optional<can_frame> frame;       // set for Ok, ErrorFrame and BusOff
  int err = 0;                          // errno for LinkDown / Error
};

class CanUnixServer;

// Classic CAN frames (struct can_frame, 16 bytes, kernel layout) over a packet socket: SocketCAN
// raw, or a Unix SOCK_SEQPACKET socket carrying exactly one can_frame per packet so that an
// emulator process can stand in for the base. All calls are non-blocking apart from the poll()
// timeout given to read(); none throws.

// Problems with a CAN interface spec that no retry can fix (empty, `unix:` without a path, a
// path longer than sun_path, an interface name longer than IFNAMSIZ - 1 or with a '/'), for
// parameter validation at start-up. Empty: the spec can work.
std::vector<std::string> validateCanSpec(const std::string& spec);

class CanTransport {
 public:
  enum class Kind : std::uint8_t { SocketCan, Unix, Fd };

  // `can0` -> openSocketCan, `unix:PATH` -> connectUnix.
  static Result<CanTransport> open(const std::string& spec,
                                   std::span<const can_filter> filters = {});

  // Raw SocketCAN socket on `ifname` with the given receive filters (empty: receive all) and all
  // error classes enabled. Fails with IoError{EAFNOSUPPORT} on kernels without AF_CAN.
  static Result<CanTransport> openSocketCan(const std::string& ifname,
                                            std::span<const can_filter> filters = {});

  // Connects to a CanUnixServer. `filters` are applied in software with SocketCAN semantics.
  static Result<CanTransport> connectUnix(const std::string& path,
                                          std::span<const can_filter> filters = {});

  // Creates the listening side for an emulator; see CanUnixServer.
  static Result<CanUnixServer> listenUnix(const std::string& path);

  // Adopts a connected packet socket, e.g. one end of socketpair(AF_UNIX, SOCK_SEQPACKET).
  static CanTransport fromFd(UniqueFd fd, std::string name = "fd",
                             std::span<const can_filter> filters = {});

  // Waits up to `timeout_ms` (poll semantics: <0 waits indefinitely) for one frame. Malformed
  // packets already queued are dropped and counted within the same call; the call never waits
  // more than once, so it neither spins nor stretches the timeout.
  CanReadResult read(int timeout_ms);

  // Sends one frame without blocking: Ok, Busy (queue full, dropped), LinkDown, InvalidArgument
  // (dlc > 8) or Error (see lastErrno()).
  IoStatus write(const can_frame& frame);

  void close() noexcept { fd_.reset(); }
  bool isOpen() const noexcept { return fd_.valid(); }
  int fd() const noexcept { return fd_.get(); }  // for an external poll loop
  Kind kind() const noexcept { return kind_; }
  const std::string& name() const noexcept { return name_; }  // interface name or socket path
  const CanCounters& counters() const noexcept { return counters_; }
  int lastErrno() const noexcept { return last_errno_; }

 private:
  CanTransport(UniqueFd fd, Kind kind, std::string name, std::span<const can_filter> filters);
  bool passesSoftwareFilter(canid_t id) const noexcept;

  UniqueFd fd_;
  Kind kind_ = Kind::Fd;
  std::string name_;
  std::vector<can_filter> filters_;  // software filtering; empty for SocketCAN (kernel filters)
  CanCounters counters_;
  int last_errno_ = 0;
};

struct CanAcceptResult {
  IoStatus status = IoStatus::Timeout;  // Ok, Timeout or Error
  std::optional<CanTransport> client;
  int err = 0;
};

// Listening Unix SOCK_SEQPACKET socket for the emulator side. Serves one client at a time by
// convention: accept(), talk until read() reports LinkDown, accept() again (backlog 1, so a second
// client is refused with EAGAIN while one is queued). Removes its socket file on destruction.
class CanUnixServer {
 public:
  ~CanUnixServer();
  CanUnixServer(const CanUnixServer&) = delete;
  CanUnixServer& operator=(const CanUnixServer&) = delete;
  CanUnixServer(CanUnixServer&& other) noexcept;
  CanUnixServer& operator=(CanUnixServer&& other) noexcept;

  CanAcceptResult accept(int timeout_ms);

  const std::string& path() const noexcept { return path_; }
  int fd() const noexcept { return fd_.get(); }

 private:
  friend class CanTransport;
  CanUnixServer(UniqueFd fd, std::string path, dev_t dev, ino_t ino) noexcept;
  void unlinkOwnSocket() noexcept;

  UniqueFd fd_;
  std::string path_;
  dev_t dev_ = 0;
  ino_t ino_ = 0;
};

}  // namespace amr::io
