// amr_mapping as a process, fed by the test over DDS (its own domain): /clock, odom ->
// base_footprint on /tf and synthetic /scan in a small room whose map the test writes as Nav2
// YAML + PGM. Localization: /map served latched cell for cell, /amcl_pose and map -> odom track
// the true pose; bad input (a scan in an unknown frame, a NaN /initialpose, odometry going back
// in time) is counted and named on /diagnostics while the node keeps localizing. SLAM: /map
// shows the room's walls; with /scan_points beside /scan, a wall only the points show is mapped,
// points off the lidars' height band are not, and clouds that never pair with their scan are a
// WARN. Start-up errors (a missing or malformed map, bad parameters): exit 2.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "mapping_probe.hpp"

namespace {

using namespace amr::test::mapping;
using amr::test::ChildProcess;

constexpr std::uint8_t kOk = 0;
constexpr std::uint8_t kWarn = 1;
constexpr std::int64_t kStepNs = 50'000'000;  // 20 Hz scans and odometry, sim time

const Pose kMapToOdom{0.5, 0.3, 0.1};  // the truth the node must find

// The robot's true path in the room: standing at (1.5, 2.5, 0.2) until the motion starts, then
// east along y 2.5, turning slowly.
std::int64_t g_motion_start_ns = 100'000'000'000;
Pose truePose(std::int64_t t_ns) {
  const double s = static_cast<double>(std::max<std::int64_t>(0, t_ns - g_motion_start_ns)) * 1e-9;
  return {1.5 + 0.25 * s, 2.5, wrap(0.2 + 0.1 * s)};
}

class Rig {
 public:
  Rig() {
    base_ = "/tmp/" + amr::test::unique("amr_mapping_room");
    room.write(base_);
  }
  // amr_mapping on sim time (the test's /clock) with `node_args`.
  void start(const std::vector<std::string>& node_args) {
    std::vector<std::string> args{"--name",  "mapping",
                                  "--param", "use_sim_time:=true",
                                  "--param", "diagnostics_period_s:=0.5"};
    args.insert(args.end(), node_args.begin(), node_args.end());
    node = std::make_unique<ChildProcess>(amr::test::binDir() + "/amr_mapping", args);
  }
  ~Rig() {
    ::unlink((base_ + ".yaml").c_str());
    ::unlink((base_ + ".pgm").c_str());
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  std::string mapYaml() const { return base_ + ".yaml"; }

  // What /scan_points carries after each /scan: nothing, the merge's returns with the scan's
  // stamp, or the same 1 ms off (never paired).
  enum class Points { kNone, kPaired, kOtherStamp };

  // One step of sim time: /clock, odometry and a scan at the new time (frame as given), then
  // its cloud as `points` says.
  void step(const std::string& frame = "base_footprint") {
    t_ns += kStepNs;
    const Pose p = truePose(t_ns);
    probe.sendClock(t_ns);
    probe.sendOdomTf(t_ns, compose(inverse(kMapToOdom), p));
    ranges_ = room.scan(p);
    probe.sendScan(t_ns, ranges_, frame);
    if (points != Points::kNone)
      probe.sendPoints(points == Points::kPaired ? t_ns : t_ns + 1'000'000, cloud(p));
  }
  // Steps every 25 ms of wall time (sim at about 2x) until `done`.
  bool runUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    auto last = Clock::now() - 1s;
    return probe.spinUntil(done, timeout, [&] {
      if (Clock::now() - last >= 25ms) {
        step();
        last = Clock::now();
      }
    });
  }
  void run(std::chrono::milliseconds d) {
    runUntil([] { return false; }, d);
  }

  // Outside the room, east of its east wall (x 5.95-6.0): walls at x 6.4 (z 0.21: the lidars'
  // plane; what a lidar sees through a door beside its jamb), 6.8 (z 0.6, a depth return) and
  // 7.2 (z 0.05, the floor), y 0.3-3.7. /scan's bins all end on the room's walls, so only the
  // points show them, and no bin clears them.
  static constexpr double kHiddenWallX = 6.4;
  static constexpr double kDepthWallX = 6.8;
  static constexpr double kFloorWallX = 7.2;

  // The cloud at true pose `p`: every finite return of the scan at the lidars' height (0.2 m),
  // the three walls above and one NaN point, in base_footprint.
  std::vector<std::array<float, 3>> cloud(const Pose& p) const {
    std::vector<std::array<float, 3>> out;
    for (std::size_t i = 0; i < ranges_.size(); ++i) {
      const double r = ranges_[i];
      if (!std::isfinite(r)) continue;
      const double a =
          -std::numbers::pi + (static_cast<double>(i) + 0.5) * std::numbers::pi / 180.0;
      out.push_back(
          {static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), 0.2F});
    }
    const Pose base_world = inverse(p);
    for (const auto& [x, z] : {std::pair{kHiddenWallX, 0.21}, std::pair{kDepthWallX, 0.6},
                               std::pair{kFloorWallX, 0.05}}) {
      for (double y = 0.3; y <= 3.7; y += 0.025) {
        const Pose q = compose(base_world, {x, y, 0.0});
        out.push_back({static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(z)});
      }
    }
    out.push_back({NAN, 0.0F, 0.2F});
    return out;
  }

  Probe probe;  // first: it chooses the domain the node inherits
  Room room;
  Points points = Points::kNone;
  std::unique_ptr<ChildProcess> node;
  std::int64_t t_ns = 100'000'000'000;  // sim time starts at 100 s

 private:
  std::string base_;
  std::vector<float> ranges_;
};

std::vector<std::string> localizationArgs(const std::string& map_yaml) {
  // Start 0.25 m and 0.1 rad off the truth.
  const Pose start = truePose(100'000'000'000);
  return {"--param", "mode:=localization",
          "--param", "map_yaml:=" + map_yaml,
          "--param", "initial_pose.mode:=pose",
          "--param", "initial_pose.x_m:=" + std::to_string(start.x + 0.2),
          "--param", "initial_pose.y_m:=" + std::to_string(start.y - 0.15),
          "--param", "initial_pose.yaw_rad:=" + std::to_string(start.yaw + 0.1),
          "--param", "initial_pose.std_xy_m:=0.3",
          "--param", "initial_pose.std_yaw_rad:=0.15"};
}

double distance(const Pose& a, const Pose& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

TEST(MappingNode, LocalizationServesTheMapAndTracksTheTruePose) {
  Rig r;
  r.start(localizationArgs(r.mapYaml()));
  // /map is latched: it arrives without a clock, cell for cell as the file says.
  ASSERT_TRUE(r.probe.spinUntil([&] { return r.probe.maps > 0; }, 15s)) << r.node->output();
  EXPECT_EQ(r.probe.map_frame, "map");
  ASSERT_EQ(r.probe.map_width, static_cast<std::uint32_t>(Room::kWidth));
  ASSERT_EQ(r.probe.map_height, static_cast<std::uint32_t>(Room::kHeight));
  EXPECT_FLOAT_EQ(r.probe.map_resolution, 0.05F);
  EXPECT_NEAR(r.probe.map_origin.x, -0.5, 1e-9);
  EXPECT_NEAR(r.probe.map_origin.y, -0.5, 1e-9);
  ASSERT_EQ(r.probe.map_data.size(), r.room.cells.size());
  std::size_t different = 0;
  for (std::size_t i = 0; i < r.room.cells.size(); ++i)
    different += r.probe.map_data[i] != r.room.cells[i] ? 1 : 0;
  EXPECT_EQ(different, 0U);

  // 4 s of sim time driving: /amcl_pose and map -> odom converge on the truth.
  const std::int64_t t_end = r.t_ns + 4'000'000'000;
  ASSERT_TRUE(r.runUntil([&] { return r.t_ns >= t_end && r.probe.poses.size() >= 10; }, 30s))
      << r.probe.poses.size() << " poses\n"
      << r.node->output();
  r.probe.spinUntil([] { return false; }, 200ms);
  EXPECT_EQ(r.probe.pose_frame, "map");
  const StampedPose last = r.probe.poses.back();
  const Pose truth = truePose(last.stamp_ns);
  EXPECT_LT(distance(last.pose, truth), 0.08) << "estimate " << last.pose.x << ", " << last.pose.y
                                              << " truth " << truth.x << ", " << truth.y;
  EXPECT_LT(std::abs(wrap(last.pose.yaw - truth.yaw)), 0.05);
  EXPECT_GT(last.cov_xx, 0.0);
  EXPECT_LT(last.cov_xx, 0.05);
  ASSERT_FALSE(r.probe.map_to_odom.empty());
  const StampedPose mo = r.probe.map_to_odom.back();
  EXPECT_LT(distance(mo.pose, kMapToOdom), 0.08);
  EXPECT_LT(std::abs(wrap(mo.pose.yaw - kMapToOdom.yaw)), 0.05);
  // Post-dated by transform_tolerance_s (0.5 s) after the scan it came from.
  EXPECT_GE(mo.stamp_ns, r.t_ns - 500'000'000);
  EXPECT_LE(mo.stamp_ns, r.t_ns + 500'000'000);
  // Between filter updates (gating) map -> odom is resent for scans without a pose: any of them
  // may be the last, so look for one that came with a pose.
  bool post_dated = false;
  for (const auto& p : r.probe.poses) {
    for (const auto& t : r.probe.map_to_odom)
      post_dated = post_dated || p.stamp_ns + 500'000'000 == t.stamp_ns;
  }
  EXPECT_TRUE(post_dated) << "map -> odom is stamped scan + 0.5 s";
}

TEST(MappingNode, BadInputIsNamedOnDiagnosticsAndTheNodeKeepsLocalizing) {
  Rig r;
  r.start(localizationArgs(r.mapYaml()));
  ASSERT_TRUE(r.runUntil(
      [&] { return r.probe.poses.size() >= 3 && r.probe.counter("input /scan", "used") > 0; }, 30s))
      << r.node->output();
  EXPECT_EQ(r.probe.counter("input /scan", "dropped_unknown_frame"), 0);
  EXPECT_EQ(r.probe.counter("initial pose", "rejected"), 0);
  EXPECT_EQ(r.probe.counter("odometry", "odometry_backwards"), 0);

  // A scan in a frame nobody publishes.
  r.step("lidar_nowhere");
  ASSERT_TRUE(
      r.runUntil([&] { return r.probe.counter("input /scan", "dropped_unknown_frame") == 1; }, 15s))
      << r.node->output();
  const Status* in = r.probe.status("input /scan");
  EXPECT_EQ(in->level, kWarn);
  EXPECT_NE(in->message.find("unknown frame"), std::string::npos) << in->message;
  EXPECT_NE(in->message.find("lidar_nowhere"), std::string::npos) << in->message;

  // A NaN pose on /initialpose: refused, the filter keeps its belief.
  r.probe.sendInitialPose({NAN, 1.0, 0.0}, 0.1, 0.1, r.t_ns);
  ASSERT_TRUE(r.runUntil([&] { return r.probe.counter("initial pose", "rejected") == 1; }, 15s))
      << r.node->output();
  const Status* ip = r.probe.status("initial pose");
  EXPECT_EQ(ip->level, kWarn);
  EXPECT_NE(ip->values.at("last_rejection").find("position.x is NaN"), std::string::npos)
      << ip->values.at("last_rejection");
  EXPECT_EQ(ip->counter("accepted"), 0);

  // Odometry back in time: the clock (a restarted simulator) steps back 3 s; odometry and scans
  // come from there on. The node re-bases its time and goes on localizing.
  r.t_ns -= 3'000'000'000;
  r.probe.sendClock(r.t_ns);
  r.probe.spinUntil([] { return false; }, 300ms);
  const std::size_t before = r.probe.poses.size();
  ASSERT_TRUE(r.runUntil(
      [&] {
        return r.probe.counter("odometry", "odometry_backwards") >= 1 &&
               r.probe.poses.size() >= before + 5;
      },
      30s))
      << r.node->output();
  const Status* od = r.probe.status("odometry");
  EXPECT_EQ(od->level, kWarn);
  EXPECT_NE(od->message.find("went back in time"), std::string::npos) << od->message;
  EXPECT_FALSE(r.node->wait(0ms).has_value()) << r.node->output();
  const StampedPose last = r.probe.poses.back();
  EXPECT_LT(last.stamp_ns, r.t_ns + 1);  // a pose from after the jump
  EXPECT_LT(distance(last.pose, truePose(last.stamp_ns)), 0.1);
  const Status* loc = r.probe.status("localization");
  ASSERT_NE(loc, nullptr);
  EXPECT_EQ(loc->level, kOk) << loc->message;
}

// SLAM in the room's frame: the map frame is where the robot starts (it stands still until
// SLAM took its first scan), then it drives for `drive_ns` of sim time. Leaves g_motion_start_ns
// at the start of the drive.
void runSlam(Rig& r, std::int64_t drive_ns, const std::vector<std::string>& extra_args = {}) {
  g_motion_start_ns = std::numeric_limits<std::int64_t>::max() / 2;
  const Pose start = truePose(0);
  std::vector<std::string> args{"--param", "mode:=slam", "--param", "map_rate_hz:=2.0", "--param",
                                "odometry_topic:=",
                                // The map frame where the robot starts: the room's frame.
                                "--param", "initial_pose.mode:=pose", "--param",
                                "initial_pose.x_m:=" + std::to_string(start.x), "--param",
                                "initial_pose.y_m:=" + std::to_string(start.y), "--param",
                                "initial_pose.yaw_rad:=" + std::to_string(start.yaw)};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  r.start(args);
  ASSERT_TRUE(r.runUntil([&] { return r.probe.counter("slam", "scans") > 0; }, 30s))
      << r.node->output();
  g_motion_start_ns = r.t_ns;
  const std::int64_t t_end = r.t_ns + drive_ns;
  ASSERT_TRUE(r.runUntil([&] { return r.t_ns >= t_end && r.probe.maps >= 2; }, 40s))
      << r.probe.maps << " maps\n"
      << r.node->output();
  r.probe.spinUntil([] { return false; }, 200ms);
}

// A mapped occupied cell within 1 cell of (x, y) on the last /map.
bool mappedNear(const Probe& probe, double x, double y) {
  const Pose& o = probe.map_origin;
  const int ci = static_cast<int>(std::floor((x - o.x) / 0.05));
  const int cj = static_cast<int>(std::floor((y - o.y) / 0.05));
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      const int i = ci + di, j = cj + dj;
      if (i < 0 || j < 0 || i >= static_cast<int>(probe.map_width) ||
          j >= static_cast<int>(probe.map_height))
        continue;
      if (probe.map_data[static_cast<std::size_t>(j) * probe.map_width + i] == 100) return true;
    }
  }
  return false;
}

TEST(MappingNode, SlamBuildsTheRoomAndPublishesMapToOdom) {
  Rig r;
  runSlam(r, 4'000'000'000);
  if (HasFatalFailure()) return;
  EXPECT_EQ(r.probe.map_frame, "map");
  EXPECT_FLOAT_EQ(r.probe.map_resolution, 0.05F);
  // Every 5th cell of the inner wall faces the robot saw (south, north, east): a mapped
  // occupied cell within 1 cell.
  const auto mapped = [&](double x, double y) { return mappedNear(r.probe, x, y); };
  int wall = 0, found = 0;
  for (double x = 1.6; x < 5.9; x += 0.25) {
    for (double y : {0.025, 3.975}) {
      if (x >= 1.0 && x < 1.3 && y > 3.0) continue;  // the stub
      ++wall;
      found += mapped(x, y) ? 1 : 0;
    }
  }
  for (double y = 0.3; y < 3.8; y += 0.25) {
    ++wall;
    found += mapped(5.975, y) ? 1 : 0;
  }
  // The box shadows part of the east wall from the path, and the last /map may be 0.5 s old.
  EXPECT_GE(found, wall * 8 / 10) << found << " of " << wall << " wall points mapped";
  // The robot's own position is free, not occupied.
  const Pose now = truePose(r.t_ns);
  EXPECT_FALSE(mapped(now.x, now.y));
  ASSERT_FALSE(r.probe.map_to_odom.empty());
  const StampedPose mo = r.probe.map_to_odom.back();
  EXPECT_LT(distance(mo.pose, kMapToOdom), 0.08);
  EXPECT_LT(std::abs(wrap(mo.pose.yaw - kMapToOdom.yaw)), 0.03);
  const Status* s = r.probe.status("slam");
  ASSERT_NE(s, nullptr);
  EXPECT_GT(s->counter("matched"), 10);
  EXPECT_EQ(s->counter("rejected"), 0);
  // Nothing on /scan_points: /scan alone, and that is no warning.
  const Status* pts = r.probe.status("input /scan_points");
  ASSERT_NE(pts, nullptr);
  EXPECT_EQ(pts->level, kOk);
  EXPECT_NE(pts->message.find("/scan's bins alone"), std::string::npos) << pts->message;
  EXPECT_EQ(pts->counter("scans_with_points"), 0);
  g_motion_start_ns = 100'000'000'000;
}

TEST(MappingNode, SlamMapsTheReturnsOfScanPointsInTheLidarsBand) {
  Rig r;
  r.points = Rig::Points::kPaired;
  runSlam(r, 3'000'000'000);
  if (HasFatalFailure()) return;
  // The wall behind the east wall, in the points only: mapped. The depth and floor returns
  // beside it, out of the default band (0.15-0.25 m): not.
  int hidden = 0, depth = 0, floor = 0, samples = 0;
  for (double y = 0.5; y < 3.55; y += 0.25) {
    ++samples;
    hidden += mappedNear(r.probe, Rig::kHiddenWallX, y) ? 1 : 0;
    depth += mappedNear(r.probe, Rig::kDepthWallX, y) ? 1 : 0;
    floor += mappedNear(r.probe, Rig::kFloorWallX, y) ? 1 : 0;
  }
  EXPECT_GE(hidden, samples * 9 / 10) << hidden << " of " << samples << " hidden wall points";
  EXPECT_EQ(depth, 0) << "depth returns (z 0.6 m) mapped";
  EXPECT_EQ(floor, 0) << "floor returns (z 0.05 m) mapped";
  // The room is still mapped and the pose right.
  EXPECT_TRUE(mappedNear(r.probe, 3.0, 3.975));
  EXPECT_TRUE(mappedNear(r.probe, 3.0, 0.025));
  ASSERT_FALSE(r.probe.map_to_odom.empty());
  const StampedPose mo = r.probe.map_to_odom.back();
  EXPECT_LT(distance(mo.pose, kMapToOdom), 0.08);
  EXPECT_LT(std::abs(wrap(mo.pose.yaw - kMapToOdom.yaw)), 0.03);

  const Status* pts = r.probe.status("input /scan_points");
  ASSERT_NE(pts, nullptr);
  EXPECT_EQ(pts->level, kOk) << pts->message;
  const long long with = pts->counter("scans_with_points");
  EXPECT_GE(with, 20);
  // Only scans before the first cloud arrived may go alone.
  EXPECT_LE(pts->counter("scans_without_points"), 3) << with << " with";
  EXPECT_GT(pts->counter("points_out_of_band"), 0);
  EXPECT_GT(pts->counter("points_in_band"), 0);
  EXPECT_GE(pts->counter("points_non_finite"), with);
  EXPECT_EQ(pts->counter("dropped_malformed"), 0);
  EXPECT_EQ(r.probe.counter("slam", "rejected"), 0);

  // Clouds that never pair with their scan (another stamp): the scans go alone, and the status
  // says so while it lasts; the node keeps mapping.
  r.points = Rig::Points::kOtherStamp;
  const long long without_before = pts->counter("scans_without_points");
  const long long slam_scans = r.probe.counter("slam", "scans");
  ASSERT_TRUE(r.runUntil(
      [&] {
        const Status* s = r.probe.status("input /scan_points");
        return s != nullptr && s->level == kWarn &&
               s->counter("scans_without_points") >= without_before + 10;
      },
      30s))
      << r.node->output();
  const Status* warn = r.probe.status("input /scan_points");
  ASSERT_NE(warn, nullptr);
  EXPECT_NE(warn->message.find("scans without their points"), std::string::npos) << warn->message;
  // The diagnostics seen before the switch may be a period old: a few paired scans after them.
  EXPECT_LE(warn->counter("scans_with_points"), with + 15);
  EXPECT_GT(r.probe.counter("slam", "scans"), slam_scans + 5);
  EXPECT_FALSE(r.node->wait(0ms).has_value()) << r.node->output();
  g_motion_start_ns = 100'000'000'000;
}

// Start-up errors: exit code 2 with the reason.
TEST(MappingNode, BadMapOrParametersAreStartUpErrorsWithExitCode2) {
  amr::test::useOwnDomain();
  const std::string dir = "/tmp/" + amr::test::unique("amr_mapping_bad");
  const std::string malformed = dir + "_malformed.yaml";
  {
    std::ofstream(malformed) << "image: room.pgm\nresolution: fine\norigin: [0, 0, 0]\n"
                             << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  const std::string broken_image = dir + "_image.yaml";
  const std::string broken_pgm = dir + "_image.pgm";
  {
    std::ofstream(broken_image) << "image: " << broken_pgm
                                << "\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::ofstream(broken_pgm, std::ios::binary) << "P5\n100 100\n255\nshort";
  }
  struct Case {
    std::vector<std::string> args;
    std::string reason;
  };
  const std::vector<Case> cases{
      {{"mode:=localization", "map_yaml:=/nonexistent/floor.yaml"}, "does not exist"},
      {{"mode:=localization", "map_yaml:=" + malformed}, "resolution"},
      {{"mode:=localization", "map_yaml:=" + broken_image}, broken_pgm},
      {{"mode:=localization"}, "map_yaml is required"},
      {{"mode:=mapping"}, "mode"},
      {{"map_rate_hz:=0"}, "map_rate_hz"},
      {{"localization.max_beams:=many"}, "localization.max_beams"},
      {{"slam.matcher.no_such_key:=1"}, "slam.matcher.no_such_key"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"--name", "mapping"};
    for (const auto& a : c.args) {
      args.emplace_back("--param");
      args.push_back(a);
    }
    const auto result = amr::test::runCommand(amr::test::binDir() + "/amr_mapping", args, 20s);
    EXPECT_EQ(result.code, 2) << c.args.back() << "\n" << result.output;
    EXPECT_NE(result.output.find(c.reason), std::string::npos) << c.reason << "\n" << result.output;
  }
  ::unlink(malformed.c_str());
  ::unlink(broken_image.c_str());
  ::unlink(broken_pgm.c_str());
}

}  // namespace
