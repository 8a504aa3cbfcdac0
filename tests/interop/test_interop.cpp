// ROS 2 interoperability, both ways: amr_interop_peer (Cyclone C API, ROS 2's QoS profiles, no
// code of libs/middleware or libs/runtime) against the real node executables, each test in its
// own domain on loopback. One test per topic and direction; each checks values, not arrival.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "amr/io/candump.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;
using Fields = std::map<std::string, std::string>;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string peer() {
  return bin("amr_interop_peer");
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

int64_t wallUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// `kind key=value key="quoted value" ...` -> {key: value}; the kind is under "".
Fields parseFields(const std::string& line) {
  Fields f;
  std::size_t i = line.find(' ');
  f[""] = line.substr(0, i);
  while (i != std::string::npos && i < line.size()) {
    while (i < line.size() && line[i] == ' ')
      ++i;
    const std::size_t eq = line.find('=', i);
    if (eq == std::string::npos) break;
    const std::string key = line.substr(i, eq - i);
    std::size_t end = 0;
    std::string value;
    if (eq + 1 < line.size() && line[eq + 1] == '"') {
      end = line.find('"', eq + 2);
      value = line.substr(eq + 2, end - eq - 2);
      if (end != std::string::npos) ++end;
    } else {
      end = line.find(' ', eq + 1);
      value = line.substr(eq + 1, end == std::string::npos ? std::string::npos : end - eq - 1);
    }
    f[key] = value;
    i = end;
  }
  return f;
}

// The peer's sample lines of one kind ("scan", "odom", ...), in arrival order.
std::vector<Fields> samples(const ChildProcess& p, const std::string& kind) {
  std::vector<Fields> out;
  std::istringstream in(p.output());
  for (std::string line; std::getline(in, line);)
    if (line.rfind(kind + " ", 0) == 0) out.push_back(parseFields(line));
  return out;
}

double num(const Fields& f, const std::string& key) {
  const auto it = f.find(key);
  return it == f.end() ? NAN : std::stod(it->second);
}

bool waitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

// `amr_interop_peer sub TOPIC TYPE --qos Q --count N` to completion (exit 0 expected).
std::unique_ptr<ChildProcess> subscribe(const std::string& topic, const std::string& type,
                                        const std::string& qos, int count, double timeout_s = 20) {
  return std::make_unique<ChildProcess>(
      peer(),
      std::vector<std::string>{"sub", topic, type, "--qos", qos, "--count", std::to_string(count),
                               "--timeout", std::to_string(timeout_s)});
}

class Interop : public ::testing::Test {
 protected:
  void SetUp() override { amr::test::useOwnDomain(); }
};

// ---- Our readers, peer writers: /cmd_vel drives the base and the simulator
// -----------------------

struct BaseRig {
  BaseRig() {
    socket = "/tmp/" + amr::test::unique("amr_interop_scout") + ".sock";
    trace = "/tmp/" + amr::test::unique("amr_interop_scout") + ".log";
    ::unlink(trace.c_str());
    emulator = std::make_unique<ChildProcess>(
        bin("amr"), std::vector<std::string>{"emulate", "scout", "--socket", socket});
    EXPECT_TRUE(emulator->waitForOutput("listening on", 10s)) << emulator->output();
    base = std::make_unique<ChildProcess>(
        bin("amr_mecanum_base"),
        std::vector<std::string>{"--name", amr::test::unique("mecanum_base"), "--param",
                                 "can_interface:=unix:" + socket, "--param",
                                 "candump_file:=" + trace});
  }
  ~BaseRig() {
    base.reset();
    emulator.reset();
    ::unlink(trace.c_str());
    ::unlink(socket.c_str());
  }
  std::vector<amr::io::CandumpRecord> motionFrames() const {
    std::ifstream in(trace);
    std::vector<amr::io::CandumpRecord> out;
    for (auto& r : amr::io::readCandumpLog(in).records)
      if (r.frame.can_id == 0x111) out.push_back(r);
    return out;
  }

  std::string socket;
  std::string trace;
  std::unique_ptr<ChildProcess> emulator;
  std::unique_ptr<ChildProcess> base;
};

bool isZero(const can_frame& f) {
  return std::all_of(std::begin(f.data), std::end(f.data), [](uint8_t b) { return b == 0; });
}

// Acceptance bounds of issue 9: a stock ROS 2 teleop (default QoS, 20 Hz) drives the base within
// 0.5 s of starting, and its death zeroes the wire within 0.3 s (cmd_timeout_s 0.2).
TEST_F(Interop, DefaultQosTwistDrivesBase) {
  BaseRig rig;
  // The base runs its 50 Hz command loop (zero) before the peer starts.
  ASSERT_TRUE(waitFor([&] { return rig.motionFrames().size() >= 5; }, 15s))
      << rig.base->output() << rig.emulator->output();

  const std::array<uint8_t, 8> expected{0x00, 0x96, 0x01, 0x2C, 0x00, 0xC8, 0x00, 0x00};
  const auto exact = [&](const can_frame& f) {
    return std::equal(expected.begin(), expected.end(), f.data);
  };
  const int64_t started_us = wallUs();
  auto teleop = std::make_unique<ChildProcess>(
      peer(), std::vector<std::string>{"pub-twist", "--qos", "default", "--rate", "20", "--vx",
                                       "0.15", "--vy", "0.2", "--wz", "0.3"});
  std::optional<int64_t> first_exact_us;
  waitFor(
      [&] {
        for (const auto& r : rig.motionFrames())
          if (r.stamp_us >= started_us && exact(r.frame))
            return (first_exact_us = r.stamp_us), true;
        return false;
      },
      5s);
  ASSERT_TRUE(first_exact_us) << "no 00 96 01 2C 00 C8 00 00 on 0x111\n"
                              << teleop->output() << rig.base->output();
  const double drive_ms = static_cast<double>(*first_exact_us - started_us) / 1000.0;
  std::printf("peer started -> exact command on the wire: %.1f ms\n", drive_ms);
  EXPECT_LE(drive_ms, 500.0);

  std::this_thread::sleep_for(1s);
  const int64_t killed_us = wallUs();
  teleop->signal(SIGKILL);
  teleop->wait(2s);
  std::this_thread::sleep_for(700ms);
  const auto frames = rig.motionFrames();
  // While the peer lived the command held: every frame from the first exact one is exact.
  std::size_t held = 0;
  for (const auto& r : frames) {
    if (r.stamp_us < *first_exact_us || r.stamp_us >= killed_us) continue;
    EXPECT_TRUE(exact(r.frame)) << r.stamp_us;
    ++held;
  }
  EXPECT_GE(held, 40U);  // 50 Hz for 1 s
  std::optional<int64_t> first_zero_us;
  for (const auto& r : frames)
    if (r.stamp_us >= killed_us && isZero(r.frame)) {
      first_zero_us = r.stamp_us;
      break;
    }
  ASSERT_TRUE(first_zero_us) << rig.base->output();
  const double stop_ms = static_cast<double>(*first_zero_us - killed_us) / 1000.0;
  std::printf("peer SIGKILLed -> zero on the wire: %.1f ms\n", stop_ms);
  EXPECT_LE(stop_ms, 300.0);
  for (const auto& r : frames)
    if (r.stamp_us >= *first_zero_us) {
      EXPECT_TRUE(isZero(r.frame)) << r.stamp_us;
    }
}

// Cameras off: they cost most of the CPU and parallel tests share it.
std::unique_ptr<ChildProcess> startSimulator() {
  return std::make_unique<ChildProcess>(
      bin("amr_simulator"),
      std::vector<std::string>{"--name", amr::test::unique("simulator"), "--params-file",
                               source("config/params/sim.yaml"), "--param",
                               "camera.enabled:=false"});
}

TEST_F(Interop, DefaultQosTwistDrivesSimulator) {
  auto sim = startSimulator();
  // A test-side observer that is itself a default-QoS ROS 2 reader of the ground truth.
  auto truth = subscribe("/sim/ground_truth", "nav_msgs/msg/Odometry", "default", 1000000, 60);
  ASSERT_TRUE(waitFor([&] { return samples(*truth, "odom").size() >= 5; }, 20s))
      << sim->output() << truth->output();
  const Fields before = samples(*truth, "odom").back();
  EXPECT_EQ(before.at("frame"), "map");
  EXPECT_EQ(before.at("child"), "base_footprint");

  // Forward and to the left, no turn, for 3 s.
  ChildProcess teleop(peer(), {"pub-twist", "--qos", "default", "--rate", "20", "--vx", "0.2",
                               "--vy", "0.1", "--wz", "0", "--duration", "3"});
  ASSERT_EQ(teleop.wait(20s), 0) << teleop.output();
  std::this_thread::sleep_for(500ms);
  const Fields after = samples(*truth, "odom").back();
  const double dx = num(after, "x") - num(before, "x");
  const double dy = num(after, "y") - num(before, "y");
  EXPECT_GT(std::hypot(dx, dy), 0.3) << dx << ", " << dy << "\n" << sim->output();
  EXPECT_NEAR(std::atan2(dy, dx), std::atan2(0.1, 0.2), 0.1) << dx << ", " << dy;
  EXPECT_NEAR(num(after, "yaw"), num(before, "yaw"), 0.05);
}

// ---- Our writers, peer readers -----------------------------------------------------------------

// The simulator's front scan: 360 rays over a full turn in lidar_front (config/robot, world.hpp).
void expectSimulatorScan(const ChildProcess& sub) {
  const auto scans = samples(sub, "scan");
  ASSERT_EQ(scans.size(), 3U) << sub.output();
  for (const auto& s : scans) {
    EXPECT_EQ(s.at("frame"), "lidar_front");
    EXPECT_EQ(s.at("n"), "360");
    EXPECT_NEAR(num(s, "angle_min"), -M_PI, 1e-5);
    EXPECT_NEAR(num(s, "angle_increment"), M_PI / 180.0, 1e-6);
    EXPECT_NEAR(num(s, "range_min"), 0.15, 1e-6);
    EXPECT_NEAR(num(s, "range_max"), 12.0, 1e-6);
    // In a 2 m corridor most rays hit a wall; the nearest one is about a metre away at most.
    EXPECT_GT(num(s, "finite"), 100);
    EXPECT_GE(num(s, "nearest"), 0.15);
    EXPECT_LT(num(s, "nearest"), 1.5);
  }
}

TEST_F(Interop, SensorDataQosReceivesScanFront) {
  auto sim = startSimulator();
  auto sub = subscribe("/scan_front", "sensor_msgs/msg/LaserScan", "sensor", 3);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << sim->output();
  expectSimulatorScan(*sub);
}

// `ros2 topic echo /scan_front` without options: a reliable reader.
TEST_F(Interop, DefaultQosReceivesScanFront) {
  auto sim = startSimulator();
  auto sub = subscribe("/scan_front", "sensor_msgs/msg/LaserScan", "default", 3);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << sim->output();
  expectSimulatorScan(*sub);
}

TEST_F(Interop, DefaultQosReceivesOdom) {
  auto sim = startSimulator();
  auto sub = subscribe("/odom", "nav_msgs/msg/Odometry", "default", 5);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << sim->output();
  for (const auto& o : samples(*sub, "odom")) {
    EXPECT_EQ(o.at("frame"), "odom");
    EXPECT_EQ(o.at("child"), "base_footprint");
    // Not commanded: the wheel odometry stays at its origin.
    EXPECT_NEAR(num(o, "x"), 0.0, 1e-3);
    EXPECT_NEAR(num(o, "y"), 0.0, 1e-3);
    EXPECT_NEAR(num(o, "vx"), 0.0, 1e-3);
  }
}

// A late tf2_ros static listener still gets the URDF's fixed joints (transient local).
TEST_F(Interop, StaticListenerQosReceivesTfStatic) {
  ChildProcess rsp(bin("amr_robot_state_publisher"), {"--name", amr::test::unique("rsp")});
  ASSERT_TRUE(rsp.waitForOutput("on /tf_static", 15s)) << rsp.output();
  std::this_thread::sleep_for(300ms);
  auto sub = subscribe("/tf_static", "tf2_msgs/msg/TFMessage", "static_listener", 1);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << rsp.output();
  std::map<std::string, Fields> by_child;
  for (const auto& t : samples(*sub, "tf"))
    by_child[t.at("child")] = t;
  ASSERT_TRUE(by_child.count("base_link")) << sub->output();
  EXPECT_EQ(by_child["base_link"].at("frame"), "base_footprint");
  EXPECT_NEAR(num(by_child["base_link"], "z"), 0.080, 1e-4);
  ASSERT_TRUE(by_child.count("lidar_front")) << sub->output();
  const Fields& lidar = by_child["lidar_front"];
  EXPECT_EQ(lidar.at("frame"), "base_link");
  EXPECT_NEAR(num(lidar, "x"), 0.336, 1e-4);
  EXPECT_NEAR(num(lidar, "y"), 0.235, 1e-4);
  EXPECT_NEAR(num(lidar, "z"), 0.120, 1e-4);
  EXPECT_NEAR(num(lidar, "qw"), 1.0, 1e-4);
}

TEST_F(Interop, DefaultQosReceivesDiagnostics) {
  auto sim = startSimulator();
  auto sub = subscribe("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "default", 2);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << sim->output();
  const auto diags = samples(*sub, "diag");
  ASSERT_FALSE(diags.empty()) << sub->output();
  for (const auto& d : diags) {
    EXPECT_NE(d.at("name").find("simulat"), std::string::npos) << d.at("name");
    EXPECT_EQ(d.at("hardware_id"), "simulation");
    EXPECT_EQ(d.count("scenario") ? d.at("scenario") : "", "corridor_static") << sub->output();
  }
}

// rclcpp::ClockQoS: what every ROS 2 node with use_sim_time reads /clock with.
TEST_F(Interop, ClockQosReceivesClock) {
  auto sim = startSimulator();
  auto sub = subscribe("/clock", "rosgraph_msgs/msg/Clock", "clock", 20);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << sim->output();
  const auto clocks = samples(*sub, "clock");
  ASSERT_EQ(clocks.size(), 20U);
  double previous_s = -1.0;
  for (const auto& c : clocks) {
    const double t_s = num(c, "sec") + 1e-9 * num(c, "nanosec");
    EXPECT_GT(t_s, previous_s);  // sim time from the scenario start, increasing
    previous_s = t_s;
  }
  EXPECT_LT(previous_s, 60.0);  // clock_start_s 0, not the wall clock
}

// robot_state_publisher subscribes /joint_states with rclcpp::SensorDataQoS.
TEST_F(Interop, RobotStatePublisherQosReceivesJointStates) {
  auto sim = startSimulator();
  auto sub = subscribe("/joint_states", "sensor_msgs/msg/JointState", "sensor", 3);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << sim->output();
  for (const auto& j : samples(*sub, "joints")) {
    EXPECT_EQ(j.at("names"),
              "front_left_wheel_joint,front_right_wheel_joint,rear_left_wheel_joint,"
              "rear_right_wheel_joint");
    EXPECT_EQ(j.at("position"), "4");
    EXPECT_EQ(j.at("velocity"), "4");
  }
}

// ---- Our writer, peer reader: /map from amr_mapping --------------------------------------------

// RViz's map display and `ros2 topic echo --qos-durability transient_local` read /map reliable,
// transient local, keep last 1. The peer joins after amr_mapping (localization mode) published
// the map once, as map_server does, and still gets it, cell for cell.
TEST_F(Interop, LatchedQosReceivesMapFromMapping) {
  const std::string base = "/tmp/" + amr::test::unique("amr_interop_map");
  constexpr int kW = 40;
  constexpr int kH = 30;
  std::vector<int> cells(static_cast<std::size_t>(kW) * kH, 0);  // row 0 at the bottom
  for (int j = 0; j < kH; ++j) {
    for (int i = 0; i < kW; ++i) {
      int& v = cells[static_cast<std::size_t>(j) * kW + i];
      if (i == 0 || j == 0 || i == kW - 1 || j == kH - 1) v = 100;
      if (i >= 30 && j >= 20 && i < kW - 1 && j < kH - 1) v = -1;  // an unknown corner
    }
  }
  {
    std::ofstream pgm(base + ".pgm", std::ios::binary);
    pgm << "P5\n" << kW << " " << kH << "\n255\n";
    for (int j = kH - 1; j >= 0; --j)
      for (int i = 0; i < kW; ++i) {
        const int v = cells[static_cast<std::size_t>(j) * kW + i];
        pgm.put(static_cast<char>(v == 100 ? 0 : v == 0 ? 254 : 205));
      }
    std::ofstream(base + ".yaml") << "image: " << base << ".pgm\nresolution: 0.05\n"
                                  << "origin: [-1.0, 2.5, 0.0]\nnegate: 0\n"
                                  << "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  std::uint32_t hash = 2166136261U;  // FNV-1a, as the peer prints it
  unsigned occupied = 0, unknown = 0;
  for (const int v : cells) {
    hash = (hash ^ static_cast<std::uint8_t>(static_cast<std::int8_t>(v))) * 16777619U;
    occupied += v == 100 ? 1 : 0;
    unknown += v == -1 ? 1 : 0;
  }
  ChildProcess mapping(bin("amr_mapping"), {"--name", "mapping", "--param", "mode:=localization",
                                            "--param", "map_yaml:=" + base + ".yaml"});
  ASSERT_TRUE(mapping.waitForOutput("serving", 15s)) << mapping.output();
  auto sub = subscribe("/map", "nav_msgs/msg/OccupancyGrid", "latched", 1);
  ASSERT_EQ(sub->wait(30s), 0) << sub->output() << mapping.output();
  const auto maps = samples(*sub, "map");
  ASSERT_EQ(maps.size(), 1U) << sub->output();
  const Fields& m = maps[0];
  EXPECT_EQ(m.at("frame"), "map");
  EXPECT_EQ(m.at("width"), std::to_string(kW));
  EXPECT_EQ(m.at("height"), std::to_string(kH));
  EXPECT_NEAR(num(m, "resolution"), 0.05, 1e-6);
  EXPECT_NEAR(num(m, "origin_x"), -1.0, 1e-9);
  EXPECT_NEAR(num(m, "origin_y"), 2.5, 1e-9);
  EXPECT_EQ(m.at("occupied"), std::to_string(occupied));
  EXPECT_EQ(m.at("unknown"), std::to_string(unknown));
  char expected_hash[16];
  std::snprintf(expected_hash, sizeof expected_hash, "%08x", hash);
  EXPECT_EQ(m.at("hash"), expected_hash);
  ::unlink((base + ".yaml").c_str());
  ::unlink((base + ".pgm").c_str());
}

// ---- Peer writer, our reader: /scan_front into amr_scan_monitor ---------------------------------

// The monitor's /diagnostics, read by the peer, carries the nearest range that the peer sent.
void expectMonitorSees(const std::string& qos, const std::string& nearest) {
  ChildProcess monitor(bin("amr_scan_monitor"), {"--name", amr::test::unique("scan_monitor")});
  ChildProcess lidar(
      peer(), {"pub-scan", "--qos", qos, "--rate", "10", "--range", "3.0", "--nearest", nearest});
  auto diag = subscribe("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "default", 1000, 60);
  // The monitor's reports that saw a scan; the first may cover part of a window only.
  const auto seen = [&] {
    std::vector<Fields> out;
    for (const auto& d : samples(*diag, "diag"))
      if (d.at("hardware_id") == "scan_monitor" &&
          d.at("name").find("/scan_front") != std::string::npos && d.count("nearest_m") &&
          d.at("nearest_m") != "none")
        out.push_back(d);
    return out;
  };
  ASSERT_TRUE(waitFor([&] { return seen().size() >= 2; }, 20s))
      << diag->output() << monitor.output() << lidar.output();
  const Fields d = seen().back();
  EXPECT_NEAR(num(d, "nearest_m"), std::stod(nearest), 1e-3) << diag->output();
  EXPECT_EQ(d.at("level"), "0") << diag->output();  // OK: scans are recent
  // Scans in the monitor's 1 s window: the peer's 10 Hz stream arrived, not a single sample.
  EXPECT_GE(num(d, "rate_hz"), 3.0) << diag->output();
  EXPECT_LE(num(d, "rate_hz"), 12.0) << diag->output();
}

TEST_F(Interop, SensorDataQosScanReachesScanMonitor) {
  expectMonitorSees("sensor", "1.25");
}

TEST_F(Interop, DefaultQosScanReachesScanMonitor) {
  expectMonitorSees("default", "1.75");
}

}  // namespace
