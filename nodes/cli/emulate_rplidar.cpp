// amr emulate rplidar --link PATH: an RPLIDAR A1 behind a pseudo-terminal. The pty's slave is
// symlinked to PATH so amr_rplidar opens it like /dev/rplidar_front. RplidarEmulator streams a
// rectangular room; flags inject garbage, truncated nodes, a health error and a disconnect
// (the pty is closed and a new one appears at PATH, as when a USB adapter is replugged).
// A pty has no DTR, so the emulated motor always runs.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "amr/protocols/rplidar_emulator.hpp"
#include "cli_validate.hpp"
#include "emulate.hpp"

namespace amr::cli {

namespace {

std::atomic<bool> g_stop_rplidar{false};  // set by SIGINT/SIGTERM

extern "C" void onRplidarStopSignal(int /*sig*/) {
  g_stop_rplidar.store(true);
}

struct RplidarOptions {
  std::string link;
  double duration_s = 0.0;
  double room_length_m = 5.0;  // along x
  double room_width_m = 3.6;   // along y
  double sensor_x_m = 0.5;     // sensor position in the room (room centre = origin)
  double sensor_y_m = -0.3;
  double scan_rate_hz = 5.5;
  double sample_rate_hz = 2000.0;
  double garbage_percent = 0.0;    // share of all bytes
  double fault_revolutions = 0.3;  // share of revolutions that carry the faults
  double truncate_percent = 0.0;   // per node, in faulted revolutions
  int health_error = -1;           // error code; < 0: healthy
  bool health_error_persistent = false;
  double silent_at_s = -1.0;  // device output lost (hung device, broken TX line)
  double silent_for_s = 1.5;
  double disconnect_at_s = -1.0;
  double disconnect_for_s = 1.0;
  double report_period_s = 1.0;
  uint32_t seed = 1;
};

using Clock = std::chrono::steady_clock;

// A pty whose slave is symlinked to `link`; we hold the slave open too so the master never
// reads EIO while no client is connected.
class PtyLink {
 public:
  // `path` may be replaced: it does not exist, or it is a symlink to a pseudo-terminal (what an
  // emulator, perhaps an earlier one that was killed, made). Anything else is a user's file.
  static bool replaceable(const std::string& path) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) < 0) return errno == ENOENT;
    if (S_ISLNK(st.st_mode) && readLink(path).rfind("/dev/pts/", 0) == 0) return true;
    std::fprintf(stderr,
                 "amr emulate rplidar: %s exists and is not an emulator's pty link; refusing to "
                 "replace it\n",
                 path.c_str());
    return false;
  }
  static std::string readLink(const std::string& path) {
    std::array<char, 256> target{};
    const ssize_t n = ::readlink(path.c_str(), target.data(), target.size() - 1);
    return n > 0 ? std::string(target.data(), static_cast<std::size_t>(n)) : std::string();
  }

  static std::optional<PtyLink> create(const std::string& link) {
    int master = -1;
    int slave = -1;
    std::array<char, 128> name{};
    if (::openpty(&master, &slave, name.data(), nullptr, nullptr) < 0) {
      std::fprintf(stderr, "openpty: %s\n", std::strerror(errno));
      return std::nullopt;
    }
    termios tio{};
    if (::tcgetattr(slave, &tio) == 0) {
      ::cfmakeraw(&tio);
      (void)::tcsetattr(slave, TCSANOW, &tio);
    }
    (void)::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
    const std::string tmp = link + ".tmp";
    if (!replaceable(tmp) || !replaceable(link)) {
      ::close(master);
      ::close(slave);
      return std::nullopt;
    }
    (void)::unlink(tmp.c_str());
    if (::symlink(name.data(), tmp.c_str()) < 0 || ::rename(tmp.c_str(), link.c_str()) < 0) {
      std::fprintf(stderr, "symlink %s -> %s: %s\n", link.c_str(), name.data(),
                   std::strerror(errno));
      ::close(master);
      ::close(slave);
      return std::nullopt;
    }
    return PtyLink(master, slave, name.data(), link);
  }
  PtyLink(PtyLink&& o) noexcept
      : master_(std::exchange(o.master_, -1)),
        slave_(std::exchange(o.slave_, -1)),
        name_(std::move(o.name_)),
        link_(std::move(o.link_)) {}
  PtyLink& operator=(PtyLink&&) = delete;
  PtyLink(const PtyLink&) = delete;
  PtyLink& operator=(const PtyLink&) = delete;
  ~PtyLink() {
    if (master_ < 0) return;
    // Only while it is still our link: someone may have put their own file there meanwhile.
    if (readLink(link_) == name_) (void)::unlink(link_.c_str());
    ::close(master_);
    ::close(slave_);
  }
  int master() const { return master_; }
  const std::string& name() const { return name_; }

 private:
  PtyLink(int master, int slave, std::string name, std::string link)
      : master_(master), slave_(slave), name_(std::move(name)), link_(std::move(link)) {}
  int master_;
  int slave_;
  std::string name_;
  std::string link_;
};

protocols::RplidarEmulator::Geometry roomGeometry(const RplidarOptions& o) {
  const double hx = o.room_length_m / 2.0;
  const double hy = o.room_width_m / 2.0;
  const double px = o.sensor_x_m;
  const double py = o.sensor_y_m;
  return [hx, hy, px, py](double a) {
    const double dx = std::cos(a);
    const double dy = std::sin(a);
    double t = std::numeric_limits<double>::infinity();
    if (dx > 1e-12) t = std::min(t, (hx - px) / dx);
    if (dx < -1e-12) t = std::min(t, (-hx - px) / dx);
    if (dy > 1e-12) t = std::min(t, (hy - py) / dy);
    if (dy < -1e-12) t = std::min(t, (-hy - py) / dy);
    return t;
  };
}

// Share g of all bytes: a node of a faulted revolution (share F) gets a burst of mean 3.5
// bytes with probability p, so g = 3.5 F p / (5 + 3.5 F p).
double garbageProbability(const RplidarOptions& o) {
  const double g = o.garbage_percent / 100.0;
  return 5.0 * g / ((1.0 - g) * 3.5 * o.fault_revolutions);
}

std::unique_ptr<protocols::RplidarEmulator> makeEmulator(const RplidarOptions& o, uint32_t seed) {
  protocols::RplidarEmulatorParams p;
  p.scan_rate_hz = o.scan_rate_hz;
  p.sample_rate_hz = o.sample_rate_hz;
  p.reset_clears_error = !o.health_error_persistent;
  p.seed = seed;
  auto emu = std::make_unique<protocols::RplidarEmulator>(p, roomGeometry(o));
  emu->setMotor(true);  // no DTR on a pty
  if (o.health_error >= 0) {
    emu->setHealth(
        {protocols::rplidar::HealthStatus::Error, static_cast<uint16_t>(o.health_error)});
  }
  protocols::RplidarFaults f;
  f.revolution_fault_probability = o.fault_revolutions;
  f.max_garbage_burst = 6;
  f.garbage_probability = garbageProbability(o);
  f.truncate_probability = o.truncate_percent / 100.0;
  emu->setFaults(f, seed);
  return emu;
}

int runRplidar(const RplidarOptions& o) {
  if (!(o.fault_revolutions > 0.0 && o.fault_revolutions <= 1.0) ||
      !(o.garbage_percent >= 0.0 && o.garbage_percent < 50.0 && garbageProbability(o) <= 1.0) ||
      !(o.truncate_percent >= 0.0 && o.truncate_percent <= 100.0) ||
      !(o.room_length_m > 0.0 && o.room_width_m > 0.0 &&
        std::abs(o.sensor_x_m) < o.room_length_m / 2.0 &&
        std::abs(o.sensor_y_m) < o.room_width_m / 2.0)) {
    std::cerr << "amr emulate rplidar: need 0 < fault-revolutions <= 1, garbage-percent low enough "
                 "for one burst per node of a faulted revolution (10% needs fault-revolutions >= "
                 "0.16), truncate in [0, 100], the sensor inside the room\n";
    return 2;
  }
  struct sigaction sa {};
  sa.sa_handler = onRplidarStopSignal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  std::unique_ptr<protocols::RplidarEmulator> emu;
  try {
    emu = makeEmulator(o, o.seed);
  } catch (const std::exception& e) {
    std::cerr << "amr emulate rplidar: " << e.what() << "\n";
    return 2;
  }
  if (!PtyLink::replaceable(o.link)) return 2;
  auto link = PtyLink::create(o.link);
  if (!link) return 1;
  std::printf(
      "amr emulate rplidar: %s -> %s, room %.2f x %.2f m, sensor at (%.2f, %.2f), "
      "%zu samples/rev; ready\n",
      o.link.c_str(), link->name().c_str(), o.room_length_m, o.room_width_m, o.sensor_x_m,
      o.sensor_y_m, emu->samplesPerRevolution());
  std::fflush(stdout);

  const Clock::time_point start = Clock::now();
  auto now = [&start] { return std::chrono::duration_cast<protocols::Time>(Clock::now() - start); };
  bool disconnected_once = false;
  std::optional<double> reconnect_at;
  uint64_t tx_dropped = 0;
  uint64_t silent_dropped = 0;
  double next_report = o.report_period_s;
  std::array<uint8_t, 512> rx{};
  const auto report = [&](double t) {
    const auto& st = emu->stats();
    std::printf(
        "amr emulate rplidar: t=%.1f scanning=%d requests=%llu revolutions=%llu "
        "faulted=%llu garbage_bytes=%llu node_bytes=%llu tx_dropped=%llu silent_dropped=%llu\n",
        t, emu->scanning() ? 1 : 0, static_cast<unsigned long long>(st.requests),
        static_cast<unsigned long long>(st.revolutions_started),
        static_cast<unsigned long long>(st.revolutions_faulted),
        static_cast<unsigned long long>(st.garbage_bytes),
        static_cast<unsigned long long>(st.node_bytes), static_cast<unsigned long long>(tx_dropped),
        static_cast<unsigned long long>(silent_dropped));
    std::fflush(stdout);
  };
  while (!g_stop_rplidar.load()) {
    const double t = protocols::toSeconds(now());
    if (o.duration_s > 0.0 && t >= o.duration_s) break;
    if (!disconnected_once && o.disconnect_at_s >= 0.0 && t >= o.disconnect_at_s) {
      disconnected_once = true;
      link.reset();
      reconnect_at = t + o.disconnect_for_s;
      std::printf("amr emulate rplidar: disconnected\n");
      std::fflush(stdout);
    }
    if (reconnect_at && t >= *reconnect_at) {
      reconnect_at.reset();
      emu = makeEmulator(o, o.seed + 1);  // a replugged device has rebooted
      auto fresh = PtyLink::create(o.link);
      if (!fresh) return 1;
      link.emplace(std::move(*fresh));
      std::printf("amr emulate rplidar: reconnected %s -> %s\n", o.link.c_str(),
                  link->name().c_str());
      std::fflush(stdout);
    }
    if (!link) {
      ::usleep(2000);
      continue;
    }
    pollfd pfd{link->master(), POLLIN, 0};
    if (::poll(&pfd, 1, 2) > 0 && (pfd.revents & POLLIN) != 0) {
      const ssize_t n = ::read(link->master(), rx.data(), rx.size());
      if (n > 0) emu->receive(std::span<const uint8_t>(rx.data(), static_cast<std::size_t>(n)));
    }
    const std::vector<uint8_t> out = emu->update(now());
    std::size_t off = 0;
    if (o.silent_at_s >= 0.0 && t >= o.silent_at_s && t < o.silent_at_s + o.silent_for_s) {
      silent_dropped += out.size();
      off = out.size();
    }
    while (off < out.size()) {
      const ssize_t w = ::write(link->master(), out.data() + off, out.size() - off);
      if (w <= 0) {
        tx_dropped += out.size() - off;  // nobody reading: the line drops it
        break;
      }
      off += static_cast<std::size_t>(w);
    }
    if (o.report_period_s > 0.0 && t >= next_report) {
      next_report += o.report_period_s;
      report(t);
    }
  }
  report(protocols::toSeconds(now()));
  std::printf("amr emulate rplidar: stopped\n");
  return 0;
}

}  // namespace

EmulatorCommand addEmulateRplidar(CLI::App& emulate) {
  auto options = std::make_shared<RplidarOptions>();
  EmulatorCommand command;
  CLI::App* app = emulate.add_subcommand(
      "rplidar", "emulate an RPLIDAR A1 on a pseudo-terminal symlinked to --link");
  app->add_option("--link", options->link, "symlink to the pty slave (amr_rplidar device)")
      ->required();
  app->add_option("--duration", options->duration_s, "exit after this many seconds (0: never)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--room-length", options->room_length_m, "room size along x (m)")
      ->check(amr::cli::numberIn(0.1, 100.0));
  app->add_option("--room-width", options->room_width_m, "room size along y (m)")
      ->check(amr::cli::numberIn(0.1, 100.0));
  app->add_option("--sensor-x", options->sensor_x_m, "sensor x in the room, centre = 0 (m)")
      ->check(amr::cli::numberIn(-50.0, 50.0));
  app->add_option("--sensor-y", options->sensor_y_m, "sensor y in the room, centre = 0 (m)")
      ->check(amr::cli::numberIn(-50.0, 50.0));
  app->add_option("--scan-rate", options->scan_rate_hz, "revolutions per second")
      ->check(amr::cli::numberIn(0.5, 20.0));
  app->add_option("--sample-rate", options->sample_rate_hz, "samples per second")
      ->check(amr::cli::numberIn(100.0, 20000.0));
  app->add_option("--garbage-percent", options->garbage_percent,
                  "share of injected random bytes in the stream (%)")
      ->check(amr::cli::numberIn(0.0, 50.0));
  app->add_option("--fault-revolutions", options->fault_revolutions,
                  "share of revolutions that carry the garbage/truncation (0..1]")
      ->check(amr::cli::numberIn(1e-6, 1.0));
  app->add_option("--truncate-percent", options->truncate_percent,
                  "partial packets: nodes cut short, per node of a faulted revolution (%)")
      ->check(amr::cli::numberIn(0.0, 100.0));
  app->add_option("--health-error", options->health_error,
                  "start in protection stop with this error code")
      ->check(amr::cli::wholeNumberIn(0, 65535));
  app->add_flag("--health-error-persistent", options->health_error_persistent,
                "RESET does not clear the health error");
  app->add_option("--silent-at", options->silent_at_s,
                  "drop all device output from this time (s) for --silent-for seconds")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--silent-for", options->silent_for_s, "silence duration (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--disconnect-at", options->disconnect_at_s,
                  "close the pty at this time (s) and re-create it --disconnect-for later")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--disconnect-for", options->disconnect_for_s, "disconnect duration (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--report", options->report_period_s, "statistics period (s, 0: never)")
      ->check(amr::cli::numberIn(0.0, 3600.0));
  app->add_option("--seed", options->seed, "seed for injected faults")
      ->check(amr::cli::wholeNumberIn(0, 4294967295.0));
  command.app = app;
  command.run = [options] { return runRplidar(*options); };
  return command;
}

}  // namespace amr::cli
