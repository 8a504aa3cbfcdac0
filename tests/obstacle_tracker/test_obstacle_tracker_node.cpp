// amr_obstacle_tracker as a process, fed over DDS by the test (use_sim_time, own domain): the
// test publishes /clock, /tf odom -> base_footprint (the robot driving at 0.2 m/s) and a
// synthetic /scan_points of a room (720 rays cast from the robot, 10 Hz) holding a 0.4 m box
// moving at 0.5 m/s and a static 0.4 m box.
//  - the moving box is one confirmed track in odom, moving, its velocity within 0.1 m/s of the
//    truth for the last 1.5 s; the static box never gives a moving track;
//  - bad input (a cloud without z, NaN points, an unknown frame, a stamp older than the last,
//    /clock going back) is counted on /diagnostics, and tracks come again after the clock jump;
//  - bad parameters: exit code 2.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using Clock = std::chrono::steady_clock;

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

using Status = amr::test::DiagnosticCopy;

struct Obstacle {
  std::uint32_t id = 0;
  double x = 0, y = 0, vx = 0, vy = 0, radius = 0, cov_vx = 0;
  bool moving = false;
};
struct Tracks {
  std::string frame;
  std::int64_t stamp_ns = 0;
  std::vector<Obstacle> obstacles;
};

// The scene in odom: a room and two axis-aligned boxes.
struct Box {
  double cx, cy, half;
};
constexpr double kRoomX0 = -2.5, kRoomX1 = 4.0, kRoomY0 = -2.8, kRoomY1 = 2.8;
constexpr double kBoxHalf = 0.2;
constexpr double kMovingX = 2.5, kMovingY0 = -1.75, kMovingVy = 0.5;  // m, m, m/s
constexpr double kStaticX = 1.0, kStaticY = 1.7;
constexpr double kRobotYaw = 0.4, kRobotSpeed = 0.2;  // rad, m/s along its heading

// Distance along (dx, dy) from (ox, oy) to the box's outline, or +inf (slab method).
double hitBox(const Box& b, double ox, double oy, double dx, double dy) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  const double o[2] = {ox, oy}, d[2] = {dx, dy}, lo[2] = {b.cx - b.half, b.cy - b.half},
               hi[2] = {b.cx + b.half, b.cy + b.half};
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < lo[i] || o[i] > hi[i]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], c = (hi[i] - o[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1 && t0 > 0.0 ? t0 : std::numeric_limits<double>::infinity();
}

// Distance to the room's walls from inside.
double hitRoom(double ox, double oy, double dx, double dy) {
  double t = std::numeric_limits<double>::infinity();
  if (dx > 1e-12) t = std::min(t, (kRoomX1 - ox) / dx);
  if (dx < -1e-12) t = std::min(t, (kRoomX0 - ox) / dx);
  if (dy > 1e-12) t = std::min(t, (kRoomY1 - oy) / dy);
  if (dy < -1e-12) t = std::min(t, (kRoomY0 - oy) / dy);
  return t;
}

struct Pose {
  double x, y, yaw;
};
Pose robotAt(double t_s) {
  return {kRobotSpeed * t_s * std::cos(kRobotYaw), kRobotSpeed * t_s * std::sin(kRobotYaw),
          kRobotYaw};
}
double movingYAt(double t_s) {
  return kMovingY0 + kMovingVy * t_s;
}

// What the test publishes, and what it reads.
class Rig {
 public:
  Rig() {
    amr::NodeOptions o;
    o.name = amr::test::unique("obstacle_tracker_probe");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    clock_pub_ = node->createPublisher(amr::topics::kClock);
    tf_pub_ = node->createPublisher(amr::topics::kTf);
    cloud_pub_ = node->createPublisher(amr::topics::kScanPoints);
    tracks_sub_ = node->createSubscription(
        amr::topics::kTrackedObstacles,
        [this](const amr::msg::TrackedObstacleArray& m, const amr::dds::SampleInfo&) {
          Tracks t;
          t.frame = std::string(amr::dds::view(m.header.frame_id));
          t.stamp_ns = amr::toNanoseconds(m.header.stamp);
          for (const auto& ob : amr::dds::view(m.obstacles))
            t.obstacles.push_back({ob.id, ob.pose.position.x, ob.pose.position.y, ob.velocity.x,
                                   ob.velocity.y, ob.radius, ob.covariance[10], ob.moving});
          received.push_back(std::move(t));
        });
    diag_sub_ = node->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& a, const amr::dds::SampleInfo&) {
          amr::test::forEachStatus(a,
                                   "obstacle_tracker: ", [this](const std::string& task, Status s) {
                                     statuses[task] = std::move(s);
                                   });
        });
  }

  void spinFor(std::chrono::milliseconds d) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end)
      node->spinOnce(5ms);
  }
  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }
  bool matched() const {
    return clock_pub_->matchedCount() > 0 && tf_pub_->matchedCount() > 0 &&
           cloud_pub_->matchedCount() > 0;
  }

  void sendClock(std::int64_t t_ns) {
    amr::msg::Clock c{};
    c.clock = amr::toTimeMsg(t_ns);
    clock_pub_->publish(c);
  }
  void sendTf(std::int64_t t_ns, const Pose& p) {
    amr::msg::TransformStamped t{};
    t.header.stamp = amr::toTimeMsg(t_ns);
    amr::dds::borrow(t.header.frame_id, odom_);
    amr::dds::borrow(t.child_frame_id, base_);
    t.transform.translation.x = p.x;
    t.transform.translation.y = p.y;
    t.transform.rotation.z = std::sin(p.yaw / 2.0);
    t.transform.rotation.w = std::cos(p.yaw / 2.0);
    amr::msg::TFMessage m{};
    amr::dds::borrow(m.transforms, &t, 1);
    tf_pub_->publish(m);
  }
  // 720 rays from the robot at time t_s, points in base_footprint.
  std::vector<std::array<float, 3>> scan(double t_s) const {
    const Pose r = robotAt(t_s);
    const Box boxes[2] = {{kMovingX, movingYAt(t_s), kBoxHalf}, {kStaticX, kStaticY, kBoxHalf}};
    std::vector<std::array<float, 3>> points;
    for (int i = 0; i < 720; ++i) {
      const double a = -M_PI + (i + 0.5) * (2.0 * M_PI / 720.0);  // in odom
      const double dx = std::cos(a), dy = std::sin(a);
      double d = hitRoom(r.x, r.y, dx, dy);
      for (const auto& b : boxes)
        d = std::min(d, hitBox(b, r.x, r.y, dx, dy));
      const double ex = d * dx, ey = d * dy;  // relative, odom axes
      const double c = std::cos(-r.yaw), s = std::sin(-r.yaw);
      points.push_back(
          {static_cast<float>(c * ex - s * ey), static_cast<float>(s * ex + c * ey), 0.2F});
    }
    return points;
  }
  // x, y, z float32 (`fields` 2 leaves out z), as scan fusion publishes /scan_points.
  void sendCloud(const std::vector<std::array<float, 3>>& points, std::int64_t stamp_ns,
                 const std::string& frame, std::size_t fields = 3) {
    frame_ = frame;
    bytes_.resize(points.size() * 12);
    if (!points.empty()) std::memcpy(bytes_.data(), points.data(), bytes_.size());
    fields_.assign(fields, amr::msg::PointField{});
    for (std::size_t i = 0; i < fields; ++i) {
      amr::dds::borrow(fields_[i].name, names_[i]);
      fields_[i].offset = static_cast<std::uint32_t>(4 * i);
      fields_[i].datatype = amr::msg::PointFieldConstants::FLOAT32;
      fields_[i].count = 1;
    }
    amr::msg::PointCloud2 m{};
    m.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(m.header.frame_id, frame_);
    m.height = 1;
    m.width = static_cast<std::uint32_t>(points.size());
    amr::dds::borrow(m.fields, fields_.data(), fields_.size());
    m.point_step = 12;
    m.row_step = static_cast<std::uint32_t>(bytes_.size());
    amr::dds::borrow(m.data, bytes_);
    m.is_dense = true;
    cloud_pub_->publish(m);
  }
  // One 10 Hz frame of the scene at `t_s` of the scene's time, stamped `stamp_ns`: clock, tf,
  // cloud; then 40 ms of spinning (2.5 x real time).
  void frame(double t_s, std::int64_t stamp_ns) {
    sendClock(stamp_ns);
    sendTf(stamp_ns, robotAt(t_s));
    sendCloud(scan(t_s), stamp_ns, "base_footprint");
    spinFor(40ms);
  }

  std::unique_ptr<amr::Node> node;
  std::vector<Tracks> received;
  std::map<std::string, Status> statuses;

 private:
  std::string odom_ = "odom", base_ = "base_footprint", frame_;
  std::string names_[3] = {"x", "y", "z"};
  std::vector<amr::msg::PointField> fields_;
  std::vector<std::uint8_t> bytes_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Clock>> clock_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::TFMessage>> tf_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::PointCloud2>> cloud_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::TrackedObstacleArray>> tracks_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub_;
};

constexpr std::int64_t kT0Ns = 100'000'000'000LL;  // the scene's time 0 on the clock
constexpr double kScanTimeS = 1.0 / 7.0;           // the node's default: window at stamp - half

std::int64_t stampAt(double t_s, std::int64_t t0_ns = kT0Ns) {
  return t0_ns + static_cast<std::int64_t>(std::llround(t_s * 1e9));
}
// Scene time of the cloud behind a /tracked_obstacles stamp: the node stamps its window half a
// revolution before the cloud (a lidar's returns span one); the test's clouds are instants.
double sceneTime(std::int64_t stamp_ns, std::int64_t t0_ns = kT0Ns) {
  return 1e-9 * static_cast<double>(stamp_ns - t0_ns) + kScanTimeS / 2.0;
}

std::string describe(const Status& s) {
  std::string out = "level " + std::to_string(s.level) + " '" + s.message + "'";
  for (const auto& [k, v] : s.values)
    out += " " + k + "=" + v;
  return out + "\n";
}

const Obstacle* nearest(const Tracks& t, double x, double y, double within_m) {
  const Obstacle* best = nullptr;
  double best_d = within_m;
  for (const auto& o : t.obstacles) {
    const double d = std::hypot(o.x - x, o.y - y);
    if (d < best_d) {
      best_d = d;
      best = &o;
    }
  }
  return best;
}

TEST(ObstacleTrackerNode, MovingBoxTrackedStaticBoxNotMovingBadInputCounted) {
  Rig rig;
  ChildProcess node(
      bin("amr_obstacle_tracker"),
      {"--name", "obstacle_tracker", "--params-file", source("config/params/obstacle_tracker.yaml"),
       "--param", "use_sim_time:=true", "--param", "diagnostics_period_s:=0.2"});
  ASSERT_TRUE(rig.spinUntil([&] { return rig.matched(); }, 20s)) << node.output();
  rig.spinFor(300ms);  // the node's readers match the writers too

  // 7 s of the scene: the box crosses from y = -1.75 to 1.75 at x = 2.5.
  for (int k = 0; k <= 70; ++k) {
    const double t = 0.1 * k;
    rig.frame(t, stampAt(t));
  }
  ASSERT_TRUE(rig.spinUntil([&] { return !rig.received.empty(); }, 5s)) << node.output();
  std::size_t with_moving_box = 0;
  std::size_t checked = 0;
  for (const auto& m : rig.received) {
    EXPECT_EQ(m.frame, "odom");
    const double t = sceneTime(m.stamp_ns);
    for (const auto& o : m.obstacles) {
      // The static box never moves, while the robot drives past it.
      if (std::hypot(o.x - kStaticX, o.y - kStaticY) < 0.6) {
        EXPECT_FALSE(o.moving) << "static box, t " << t << ": v (" << o.vx << ", " << o.vy << ")";
      }
    }
    if (t < 5.0) continue;  // the last 1.5 s (the track has had 3 s)
    ++checked;
    const Obstacle* o = nearest(m, kMovingX, movingYAt(t), 0.3);
    if (o == nullptr) continue;
    ++with_moving_box;
    EXPECT_TRUE(o->moving) << "t " << t;
    EXPECT_LT(std::hypot(o->vx, o->vy - kMovingVy), 0.1)
        << "t " << t << ": v (" << o->vx << ", " << o->vy << ")";
    EXPECT_GT(o->cov_vx, 0.0);
    EXPECT_GT(o->radius, 0.1);
    EXPECT_LT(o->radius, 0.4);
  }
  double sum2 = 0.0;
  for (const auto& m : rig.received) {
    const double tm = sceneTime(m.stamp_ns);
    if (tm < 5.0) continue;
    if (const Obstacle* o = nearest(m, kMovingX, movingYAt(tm), 0.3))
      sum2 += std::pow(std::hypot(o->vx, o->vy - kMovingVy), 2);
  }
  std::printf(
      "moving box: %zu of %zu messages in the last 1.5 s with its track, RMS velocity "
      "error %.3f m/s\n",
      with_moving_box, checked,
      with_moving_box > 0 ? std::sqrt(sum2 / static_cast<double>(with_moving_box)) : NAN);
  EXPECT_GE(checked, 10U);
  EXPECT_EQ(with_moving_box, checked) << "the moving box is tracked in every message of the last "
                                         "1.5 s";
  // The same track throughout the last 1.5 s.
  std::map<std::uint32_t, int> ids;
  for (const auto& m : rig.received)
    if (sceneTime(m.stamp_ns) >= 5.0)
      if (const Obstacle* o = nearest(m, kMovingX, movingYAt(sceneTime(m.stamp_ns)), 0.3))
        ++ids[o->id];
  EXPECT_EQ(ids.size(), 1U);

  // Bad input, one kind per frame (the cloud reader keeps 2 samples), good frames in between.
  const std::string input = "input /scan_points";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  double t = 7.1;
  const auto good = [&] {
    rig.frame(t, stampAt(t));
    t += 0.1;
  };
  auto points = rig.scan(t);
  rig.sendClock(stampAt(t));
  rig.sendCloud(points, stampAt(t), "base_footprint", 2);  // no z
  good();
  points = rig.scan(t);
  points[0][0] = nan;
  points[1][1] = nan;
  rig.sendClock(stampAt(t));
  rig.sendTf(stampAt(t), robotAt(t));
  rig.sendCloud(points, stampAt(t), "base_footprint");  // two NaN points, the rest used
  rig.spinFor(40ms);
  t += 0.1;
  good();
  rig.sendCloud(rig.scan(t), stampAt(t - 1.0), "base_footprint");  // older than the last used
  good();
  // An unknown frame: held until the filter's timeout (0.3 s of the node's clock), then dropped.
  rig.sendCloud(rig.scan(t), stampAt(t - 0.05), "nowhere");
  good();
  ASSERT_TRUE(rig.spinUntil(
      [&] {
        const Status& s = rig.statuses[input];
        return s.counter("dropped_malformed") >= 1 && s.counter("points_non_finite") >= 2 &&
               s.counter("tf_dropped") >= 2;
      },
      10s, good))
      << describe(rig.statuses[input]) << node.output();
  {
    const Status s = rig.statuses[input];
    EXPECT_EQ(s.level, 1) << s.message;  // WARN
    EXPECT_EQ(s.counter("dropped_malformed"), 1);
    EXPECT_EQ(s.counter("points_non_finite"), 2);
    EXPECT_GE(s.counter("tf_dropped_out_of_order") + s.counter("dropped_time_backwards"), 1);
    EXPECT_EQ(s.counter("tf_dropped_unreachable") + s.counter("tf_dropped_timeout"), 1);
    EXPECT_NE(s.values.at("last_malformed").find("no_xyz"), std::string::npos)
        << s.values.at("last_malformed");
    EXPECT_NE(s.values.at("last_tf_drop").find("nowhere"), std::string::npos);
  }
  ASSERT_FALSE(node.wait(0ms).has_value()) << node.output();

  // /clock goes back 50 s (a simulator restart): counted, the tracks forgotten, and the box is
  // tracked again on the new time line.
  const std::int64_t t1 = kT0Ns - 50'000'000'000LL;
  const std::size_t before = rig.received.size();
  for (int k = 0; k <= 40; ++k) {
    const double ts = 0.1 * k;
    rig.frame(ts, stampAt(ts, t1));
  }
  ASSERT_TRUE(rig.spinUntil(
      [&] {
        return rig.statuses[input].counter("clock_jumps_back") >= 1 &&
               rig.received.size() > before + 20;
      },
      10s))
      << node.output();
  const Tracks& last = rig.received.back();
  ASSERT_LT(last.stamp_ns, kT0Ns) << "stamps of the new time line";
  const double ts = sceneTime(last.stamp_ns, t1);
  const Obstacle* o = nearest(last, kMovingX, movingYAt(ts), 0.3);
  ASSERT_NE(o, nullptr) << "tracked again after the clock jump";
  EXPECT_TRUE(o->moving);
  EXPECT_LT(std::hypot(o->vx, o->vy - kMovingVy), 0.1);
  const auto& tracks_status = rig.statuses["tracks /tracked_obstacles"];
  EXPECT_GE(tracks_status.counter("tracks_confirmed"), 2);

  node.signal(SIGINT);
  EXPECT_EQ(node.wait(10s), 0) << node.output();
}

TEST(ObstacleTrackerNode, BadParametersExitWithTwo) {
  const std::vector<std::vector<std::string>> cases = {
      {"--param", "no_such_key:=1"},
      {"--param", "scan_time_s:=fast"},
      {"--param", "tracks.confirm_hits:=0"},
      {"--param", "window.width_m:=-6.0"},
      {"--param", "global_frame:=base_footprint"},
      {"--param", "background.slow_time_constant_s:=0.0"},
      {"--param", "blobs.min_area_m2:=2.0"},  // above max_area_m2
  };
  for (const auto& args : cases) {
    const auto r = amr::test::runCommand(bin("amr_obstacle_tracker"), args, 20s);
    EXPECT_EQ(r.code, 2) << args[1] << "\n" << r.output;
    EXPECT_FALSE(r.output.empty()) << args[1];
  }
}

}  // namespace
