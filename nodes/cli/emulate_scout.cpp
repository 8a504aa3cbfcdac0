// amr emulate scout --socket PATH: a Scout mini on a Unix SOCK_SEQPACKET socket (one 16-byte
// struct can_frame per packet), for amr_mecanum_base with can_interface unix:PATH. Runs the
// ScoutEmulator in real time; timed flags inject faults, counted from the first connection.
#include <linux/can.h>
#include <linux/can/error.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "amr/io/can_transport.hpp"
#include "amr/kinematics/mecanum.hpp"
#include "amr/protocols/scout_emulator.hpp"
#include "amr/protocols/socketcan_adapter.hpp"
#include "cli_validate.hpp"
#include "emulate.hpp"

namespace amr::cli {

namespace {

std::atomic<bool> g_stop{false};  // set by SIGINT/SIGTERM; the only state a handler may touch

extern "C" void onStopSignal(int /*sig*/) {
  g_stop.store(true);
}

// A fault switched on at `at_s` for `for_s` seconds (0: until exit); negative `at_s`: never.
struct TimedFlag {
  double at_s = -1.0;
  double for_s = 0.0;
  bool activeAt(double t) const {
    return at_s >= 0.0 && t >= at_s && (for_s <= 0.0 || t < at_s + for_s);
  }
};

struct ScoutOptions {
  std::string socket;
  double duration_s = 0.0;
  TimedFlag estop;
  TimedFlag silent;
  TimedFlag rc;
  double rc_angular_radps = 0.3;
  double error_at_s = -1.0;
  uint16_t error_bits = protocols::agilex::system_error::kMotor1Comm;
  double bus_off_at_s = -1.0;  // the adapter reports bus-off (an error frame) once
  double garbage_at_s = -1.0;
  std::size_t garbage_count = 10;
  // The same nominal geometry as amr_mecanum_base's defaults (amr_kinematics).
  kinematics::MecanumGeometry geometry;
  double report_period_s = 0.5;
  uint32_t seed = 1;
};

using Clock = std::chrono::steady_clock;

protocols::ScoutEmulatorParams emulatorParams(const ScoutOptions& o) {
  const kinematics::MecanumGeometry& g = o.geometry;
  protocols::ScoutEmulatorParams p;
  p.wheel_radius_m = g.wheel_radius_m;
  p.half_length_m = g.half_length_m;
  p.half_width_m = g.half_width_m;
  p.seed = o.seed;
  return p;
}

int runScout(const ScoutOptions& o) {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  auto server = io::CanTransport::listenUnix(o.socket);
  if (!server) {
    std::cerr << "amr emulate scout: " << server.error().message() << "\n";
    return 1;
  }
  std::optional<protocols::ScoutEmulator> built;
  try {
    built.emplace(emulatorParams(o));
  } catch (const std::invalid_argument& e) {
    std::cerr << "amr emulate scout: " << e.what() << "\n";
    return 2;
  }
  protocols::ScoutEmulator& emu = *built;
  const Clock::time_point start = Clock::now();
  auto now = [&start] { return std::chrono::duration_cast<protocols::Time>(Clock::now() - start); };
  std::printf("amr emulate scout: listening on %s\n", o.socket.c_str());
  std::fflush(stdout);

  std::optional<io::CanTransport> client;
  std::optional<protocols::Time> first_connect;
  bool estop = false;
  bool silent = false;
  bool rc = false;
  bool error_done = false;
  bool garbage_done = false;
  bool bus_off_done = false;
  constexpr auto kTick = std::chrono::milliseconds(5);
  protocols::Time next_tick{};
  protocols::Time next_report{};
  uint64_t tx_dropped = 0;

  while (!g_stop.load()) {
    if (o.duration_s > 0.0 && protocols::toSeconds(now()) >= o.duration_s) break;
    if (!client) {
      auto accepted = server.value().accept(100);
      if (accepted.status == io::IoStatus::Ok && accepted.client) {
        client = std::move(accepted.client);
        if (!first_connect) first_connect = now();
        std::printf("amr emulate scout: client connected\n");
        std::fflush(stdout);
      }
      // Without a host the body still moves on (and times out its command).
      (void)emu.update(now());
      continue;
    }
    const auto t = now();
    const int wait_ms =
        t >= next_tick
            ? 0
            : static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(next_tick - t).count());
    const io::CanReadResult r = client->read(wait_ms);
    if (r.status == io::IoStatus::Ok && r.frame) {
      if (auto f = protocols::agilex::fromSocketCan(*r.frame)) emu.receive(*f, now());
    } else if (r.status == io::IoStatus::LinkDown || r.status == io::IoStatus::Error) {
      std::printf("amr emulate scout: client gone (%s)\n",
                  std::string(io::toString(r.status)).c_str());
      std::fflush(stdout);
      client.reset();
      continue;
    }
    const auto tn = now();
    if (tn < next_tick) continue;
    next_tick = tn + kTick;

    const double since = protocols::toSeconds(tn - *first_connect);
    if (o.estop.activeAt(since) != estop) {
      estop = !estop;
      emu.setEstop(estop);
      std::printf("amr emulate scout: e-stop %s\n", estop ? "on" : "off");
    }
    if (o.silent.activeAt(since) != silent) {
      silent = !silent;
      emu.setSilent(silent);
      std::printf("amr emulate scout: silent %s\n", silent ? "on" : "off");
    }
    if (o.rc.activeAt(since) != rc) {
      rc = !rc;
      emu.setRemoteControl(rc, {0.0, 0.0, o.rc_angular_radps});
      std::printf("amr emulate scout: RC override %s\n", rc ? "on" : "off");
    }
    if (!error_done && o.error_at_s >= 0.0 && since >= o.error_at_s) {
      error_done = true;
      emu.setErrorBits(o.error_bits);
      std::printf("amr emulate scout: error bits 0x%04x\n", o.error_bits);
    }
    if (!bus_off_done && o.bus_off_at_s >= 0.0 && since >= o.bus_off_at_s) {
      bus_off_done = true;
      can_frame err{};
      err.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
      err.can_dlc = CAN_ERR_DLC;
      if (client->write(err) != io::IoStatus::Ok) ++tx_dropped;
      std::printf("amr emulate scout: bus-off error frame\n");
    }
    if (!garbage_done && o.garbage_at_s >= 0.0 && since >= o.garbage_at_s) {
      garbage_done = true;
      emu.injectGarbage(o.garbage_count);
      std::printf("amr emulate scout: %zu garbage frames\n", o.garbage_count);
    }
    for (const auto& f : emu.update(tn)) {
      if (client->write(protocols::agilex::toSocketCan(f)) != io::IoStatus::Ok) ++tx_dropped;
    }
    if (tn >= next_report) {
      next_report = tn + protocols::fromSeconds(o.report_period_s);
      const auto p = emu.truePose();
      const auto v = emu.trueTwist();
      std::printf(
          "amr emulate scout: t=%.3f pose x=%.4f y=%.4f yaw=%.4f twist vx=%.3f vy=%.3f wz=%.3f "
          "mode=%d rx=%llu accepted=%llu ignored=%llu dropped=%llu\n",
          since, p.x_m, p.y_m, p.yaw_rad, v.vx_mps, v.vy_mps, v.wz_radps,
          static_cast<int>(emu.controlMode()),
          static_cast<unsigned long long>(emu.stats().rx_frames),
          static_cast<unsigned long long>(emu.stats().rx_motion_accepted),
          static_cast<unsigned long long>(emu.stats().rx_motion_ignored),
          static_cast<unsigned long long>(tx_dropped));
    }
    std::fflush(stdout);
  }
  std::printf("amr emulate scout: stopped\n");
  return 0;
}

}  // namespace

EmulatorCommand addEmulateScout(CLI::App& emulate) {
  auto options = std::make_shared<ScoutOptions>();
  EmulatorCommand command;
  CLI::App* app = emulate.add_subcommand(
      "scout", "emulate a Scout mini (Mecanum) on a Unix SOCK_SEQPACKET CAN socket");
  app->add_option("--socket", options->socket,
                  "socket path (amr_mecanum_base can_interface unix:PATH)")
      ->required();
  app->add_option("--duration", options->duration_s, "exit after this many seconds (0: never)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--estop-at", options->estop.at_s,
                  "e-stop this many seconds after the first connection")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--estop-for", options->estop.for_s, "e-stop duration in s (0: until exit)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--silent-at", options->silent.at_s, "stop sending feedback at this time (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--silent-for", options->silent.for_s, "silence duration in s (0: until exit)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--rc-at", options->rc.at_s, "RC transmitter takes over at this time (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--rc-for", options->rc.for_s, "RC override duration in s (0: until exit)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--rc-angular", options->rc_angular_radps, "turn rate the RC commands (rad/s)")
      ->check(amr::cli::numberIn(-10.0, 10.0));
  app->add_option("--error-at", options->error_at_s, "set error bits at this time (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--error-bits", options->error_bits, "0x211 error word to set (e.g. 8)")
      ->check(amr::cli::wholeNumberIn(0, 65535));
  app->add_option("--bus-off-at", options->bus_off_at_s,
                  "send a bus-off error frame (as the CAN adapter would) at this time (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--garbage-at", options->garbage_at_s, "send malformed frames at this time (s)")
      ->check(amr::cli::numberIn(0.0, 1e6));
  app->add_option("--garbage-count", options->garbage_count, "how many malformed frames")
      ->check(amr::cli::wholeNumberIn(0, 1e6));
  app->add_option("--wheel-radius", options->geometry.wheel_radius_m, "wheel radius (m)")
      ->check(amr::cli::numberIn(0.001, 10.0));
  app->add_option("--half-length", options->geometry.half_length_m, "centre to axles (m)")
      ->check(amr::cli::numberIn(0.001, 10.0));
  app->add_option("--half-width", options->geometry.half_width_m,
                  "centre to wheel contact, sideways (m)")
      ->check(amr::cli::numberIn(0.001, 10.0));
  app->add_option("--report", options->report_period_s, "true-pose report period (s)")
      ->check(amr::cli::numberIn(0.0, 3600.0));
  app->add_option("--seed", options->seed, "seed for garbage payloads")
      ->check(amr::cli::wholeNumberIn(0, 4294967295.0));
  command.app = app;
  command.run = [options] { return runScout(*options); };
  return command;
}

}  // namespace amr::cli
