#include "amr/io/can_transport.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <utility>

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "fd_util.hpp"

namespace amr::io {
namespace {

constexpr std::string_view kUnixPrefix = "unix:";
// Upper bound on packets examined per read(): bounds the work of one call under a flood of bad
// packets while still draining them quickly.
constexpr int kMaxPacketsPerRead = 64;

bool isLinkDownErrno(int e) noexcept {
  return e == ENETDOWN || e == ENETUNREACH || e == ENODEV || e == ENXIO || e == EPIPE ||
         e == ECONNRESET || e == ENOTCONN || e == ECONNREFUSED || e == EIO;
}

Result<sockaddr_un> unixAddress(const std::string& path, const char* what) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(addr.sun_path)) {
    return IoError{ENAMETOOLONG, std::string(what) + " unix:" + path + " (path empty or too long)"};
  }
  std::memcpy(addr.sun_path, path.data(), path.size());
  return addr;
}

}  // namespace

std::vector<std::string> validateCanSpec(const std::string& spec) {
  std::vector<std::string> errors;
  if (spec.rfind(kUnixPrefix, 0) == 0) {
    const std::size_t length = spec.size() - kUnixPrefix.size();
    if (length == 0) {
      errors.emplace_back("'" + spec +
                          "' needs a socket path after 'unix:' (unix:/tmp/scout.sock)");
    } else if (length >= sizeof(sockaddr_un{}.sun_path)) {
      errors.emplace_back("'" + spec + "': the socket path is longer than " +
                          std::to_string(sizeof(sockaddr_un{}.sun_path) - 1) + " bytes");
    }
  } else if (spec.empty() || spec.size() >= IFNAMSIZ || spec.find('/') != std::string::npos) {
    errors.emplace_back("'" + spec + "' is not a CAN interface name (1 to " +
                        std::to_string(IFNAMSIZ - 1) + " characters, no '/'; or unix:PATH)");
  }
  return errors;
}

CanTransport::CanTransport(UniqueFd fd, Kind kind, std::string name,
                           std::span<const can_filter> filters)
    : fd_(std::move(fd)),
      kind_(kind),
      name_(std::move(name)),
      filters_(filters.begin(), filters.end()) {
  // MSG_DONTWAIT is used on every call anyway; O_NONBLOCK also protects callers that hand the
  // descriptor to their own poll loop.
  if (fd_) detail::setNonBlocking(fd_.get());
}

Result<CanTransport> CanTransport::open(const std::string& spec,
                                        std::span<const can_filter> filters) {
  if (spec.starts_with(kUnixPrefix)) {
    return connectUnix(spec.substr(kUnixPrefix.size()), filters);
  }
  return openSocketCan(spec, filters);
}

// NOTE: untested on the development machine, whose kernel has no AF_CAN (socket() fails with
// EAFNOSUPPORT, which is the path the tests cover). Verify on the robot with `candump` alongside.
Result<CanTransport> CanTransport::openSocketCan(const std::string& ifname,
                                                 std::span<const can_filter> filters) {
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    return IoError{EINVAL, "CAN interface name '" + ifname + "' (empty or longer than 15)"};
  }
  UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
  if (!fd) return detail::errnoError("socket(PF_CAN, SOCK_RAW, CAN_RAW) for " + ifname);

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.data(), ifname.size());
  if (::ioctl(fd.get(), SIOCGIFINDEX, &ifr) < 0) {
    return detail::errnoError("SIOCGIFINDEX " + ifname);
  }

  // Filters go in before bind() so no unfiltered frame is queued in between.
  if (!filters.empty()) {
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size_bytes())) < 0) {
      return detail::errnoError("setsockopt(CAN_RAW_FILTER) on " + ifname);
    }
  }
  // Bus-off and controller/protocol problems are what the base driver must react to;
  // CAN_ERR_BUSERROR may flood on a miswired bus but is counted, not logged per frame.
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                                  CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR |
                                  CAN_ERR_RESTARTED;
  if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0) {
    return detail::errnoError("setsockopt(CAN_RAW_ERR_FILTER) on " + ifname);
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) < 0) {
    return detail::errnoError("bind CAN " + ifname);
  }
  return CanTransport(std::move(fd), Kind::SocketCan, ifname, {});
}

Result<CanTransport> CanTransport::connectUnix(const std::string& path,
                                               std::span<const can_filter> filters) {
  auto addr = unixAddress(path, "connect");
  if (!addr) return addr.error();
  UniqueFd fd(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd) return detail::errnoError("socket(AF_UNIX, SOCK_SEQPACKET)");
  // A non-blocking Unix connect completes at once or fails (ENOENT/ECONNREFUSED: no server,
  // EAGAIN: server backlog full); it never returns EINPROGRESS.
  int r = 0;
  do {
    r = ::connect(fd.get(), reinterpret_cast<const sockaddr*>(&addr.value()), sizeof(sockaddr_un));
  } while (r < 0 && errno == EINTR);
  if (r < 0) return detail::errnoError("connect unix:" + path);
  return CanTransport(std::move(fd), Kind::Unix, path, filters);
}

Result<CanUnixServer> CanTransport::listenUnix(const std::string& path) {
  auto addr = unixAddress(path, "listen");
  if (!addr) return addr.error();

  // Replace a stale socket left by a crashed emulator, but never delete anything else.
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) return IoError{EEXIST, "listen unix:" + path + " (not a socket)"};
    if (::unlink(path.c_str()) < 0) return detail::errnoError("unlink stale unix:" + path);
  }

  UniqueFd fd(::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd) return detail::errnoError("socket(AF_UNIX, SOCK_SEQPACKET)");
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr.value()), sizeof(sockaddr_un)) < 0) {
    return detail::errnoError("bind unix:" + path);
  }
  if (::listen(fd.get(), 1) < 0) {
    IoError e = detail::errnoError("listen unix:" + path);
    ::unlink(path.c_str());
    return e;
  }
  if (::lstat(path.c_str(), &st) < 0) st = {};
  return CanUnixServer(std::move(fd), path, st.st_dev, st.st_ino);
}

CanTransport CanTransport::fromFd(UniqueFd fd, std::string name,
                                  std::span<const can_filter> filters) {
  return CanTransport(std::move(fd), Kind::Fd, std::move(name), filters);
}

bool CanTransport::passesSoftwareFilter(canid_t id) const noexcept {
  if (filters_.empty() || (id & CAN_ERR_FLAG) != 0) return true;
  for (const can_filter& f : filters_) {
    // Same rule as af_can: match when the masked bits agree; CAN_INV_FILTER negates the match.
    const bool inverted = (f.can_id & CAN_INV_FILTER) != 0;
    const canid_t mask = f.can_mask & ~CAN_ERR_FLAG;
    const bool match = ((id ^ (f.can_id & ~CAN_INV_FILTER)) & mask) == 0;
    if (match != inverted) return true;
  }
  return false;
}

CanReadResult CanTransport::read(int timeout_ms) {
  CanReadResult out;
  if (!fd_) {
    out.status = IoStatus::LinkDown;
    out.err = EBADF;
    return out;
  }
  short revents = 0;
  const int ready = detail::pollOne(fd_.get(), POLLIN, timeout_ms, revents);
  if (ready < 0) {
    ++counters_.errors;
    last_errno_ = out.err = errno;
    out.status = IoStatus::Error;
    return out;
  }
  if (ready == 0) return out;  // Timeout

  for (int i = 0; i < kMaxPacketsPerRead; ++i) {
    // Larger than a frame so oversized packets are seen as such rather than silently truncated.
    alignas(can_frame) std::array<unsigned char, 64> buf{};
    const ssize_t n = ::recv(fd_.get(), buf.data(), buf.size(), MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (e == EAGAIN || e == EWOULDBLOCK) return out;  // only bad packets were queued
      ++counters_.errors;
      last_errno_ = out.err = e;
      out.status = isLinkDownErrno(e) ? IoStatus::LinkDown : IoStatus::Error;
      return out;
    }
    if (n == 0) {
      // A zero-length packet and an orderly shutdown both read as 0; the hang-up tells them apart.
      short now = 0;
      if (detail::pollOne(fd_.get(), POLLIN | POLLRDHUP, 0, now) > 0 &&
          (now & (POLLHUP | POLLRDHUP)) != 0) {
        last_errno_ = out.err = ECONNRESET;
        out.status = IoStatus::LinkDown;
        return out;
      }
      ++counters_.malformed;
      continue;
    }
    if (static_cast<std::size_t>(n) != sizeof(can_frame)) {
      ++counters_.malformed;
      continue;
    }
    can_frame frame{};
    std::memcpy(&frame, buf.data(), sizeof(frame));
    if (frame.len > CAN_MAX_DLEN) {
      ++counters_.malformed;
      continue;
    }
    if ((frame.can_id & CAN_ERR_FLAG) != 0) {
      ++counters_.error_frames;
      const bool bus_off = (frame.can_id & CAN_ERR_BUSOFF) != 0;
      if (bus_off) ++counters_.bus_off;
      out.status = bus_off ? IoStatus::BusOff : IoStatus::ErrorFrame;
      out.frame = frame;
      return out;
    }
    if (!passesSoftwareFilter(frame.can_id)) {
      ++counters_.filtered;
      continue;
    }
    ++counters_.frames_rx;
    out.status = IoStatus::Ok;
    out.frame = frame;
    return out;
  }
  return out;  // Timeout: a flood of bad packets; the next call continues draining
}

IoStatus CanTransport::write(const can_frame& frame) {
  if (!fd_) {
    last_errno_ = EBADF;
    return IoStatus::LinkDown;
  }
  if (frame.len > CAN_MAX_DLEN) {
    last_errno_ = EINVAL;
    return IoStatus::InvalidArgument;
  }
  for (;;) {
    // MSG_NOSIGNAL: a vanished emulator must give EPIPE, not kill the node with SIGPIPE.
    const ssize_t n = ::send(fd_.get(), &frame, sizeof(frame), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof(frame))) {
      ++counters_.frames_tx;
      return IoStatus::Ok;
    }
    if (n >= 0) {  // a packet socket never sends part of a packet; treat as a fault
      ++counters_.errors;
      last_errno_ = EIO;
      return IoStatus::Error;
    }
    const int e = errno;
    if (e == EINTR) continue;
    last_errno_ = e;
    // ENOBUFS is SocketCAN's "tx queue full" (typically no ACK on the bus): transient, not down.
    if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) {
      ++counters_.tx_busy;
      return IoStatus::Busy;
    }
    ++counters_.errors;
    return isLinkDownErrno(e) ? IoStatus::LinkDown : IoStatus::Error;
  }
}

CanUnixServer::CanUnixServer(UniqueFd fd, std::string path, dev_t dev, ino_t ino) noexcept
    : fd_(std::move(fd)), path_(std::move(path)), dev_(dev), ino_(ino) {}

CanUnixServer::~CanUnixServer() {
  unlinkOwnSocket();
}

CanUnixServer::CanUnixServer(CanUnixServer&& other) noexcept
    : fd_(std::move(other.fd_)),
      path_(std::exchange(other.path_, {})),
      dev_(other.dev_),
      ino_(other.ino_) {}

CanUnixServer& CanUnixServer::operator=(CanUnixServer&& other) noexcept {
  if (this != &other) {
    unlinkOwnSocket();
    fd_ = std::move(other.fd_);
    path_ = std::exchange(other.path_, {});
    dev_ = other.dev_;
    ino_ = other.ino_;
  }
  return *this;
}

void CanUnixServer::unlinkOwnSocket() noexcept {
  if (!fd_ || path_.empty()) return;
  // Only remove the file if it is still ours; a newer server may already have replaced it.
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && st.st_dev == dev_ && st.st_ino == ino_) {
    ::unlink(path_.c_str());
  }
  fd_.reset();
}

CanAcceptResult CanUnixServer::accept(int timeout_ms) {
  CanAcceptResult out;
  if (!fd_) {
    out.status = IoStatus::Error;
    out.err = EBADF;
    return out;
  }
  short revents = 0;
  const int ready = detail::pollOne(fd_.get(), POLLIN, timeout_ms, revents);
  if (ready < 0) {
    out.status = IoStatus::Error;
    out.err = errno;
    return out;
  }
  if (ready == 0) return out;
  UniqueFd client(::accept4(fd_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
  if (!client) {
    const int e = errno;
    // The client may have given up between poll() and accept(): nothing to serve yet.
    if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR || e == ECONNABORTED) return out;
    out.status = IoStatus::Error;
    out.err = e;
    return out;
  }
  out.status = IoStatus::Ok;
  out.client = CanTransport::fromFd(std::move(client), path_);
  return out;
}

}  // namespace amr::io
