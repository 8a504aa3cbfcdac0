// amr_bench_control_latency: the latency from a lidar scan to the /cmd_vel that uses it, through
// the real processes (issue 15, target p99 <= 10 ms): amr_robot_state_publisher (the lidar
// mounts on /tf_static), amr_scan_fusion and amr_controller run as child processes on their own
// DDS domain, and this process plays the lidar drivers and odometry:
//  - /tf odom -> base_footprint and /odometry/filtered at 50 Hz (the robot stands still), a
//    straight /plan in odom;
//  - raw LaserScans on /scan_front and /scan_rear at about 10 Hz each (every 100.3 and 99.6 ms,
//    so their phase to the odometry and to the controller's timer drifts; 360 rays over 0.1 s,
//    a 3 m room, a 0.4 m wide obstacle 1 m in front of the front lidar), each stamped so its
//    last ray is now. By default odometry runs on its own 50 Hz schedule, as on the robot, so
//    the newest sample is up to 20 ms older than a scan's last ray (the fusion extrapolates it,
//    max_extrapolation_s); --aligned-odometry sends a sample at the last ray's time just before
//    each scan instead (nothing to extrapolate).
// Each scan becomes one /scan_points stamped with the scan's last ray (ScanMerger; two scans
// delivered together make one, with the newer stamp), and the controller's status names the
// stamp of the points its cycle used (points_stamp). Per scan the bench measures the time from
// publishing the scan to receiving the first controller/status whose points are that new (the
// cycle that used it), and to the last /cmd_vel received by then (the cycle sends /cmd_vel just
// before its status); and, to split the path, to this process's receipt of the first
// /scan_points that holds the scan (the fusion's part, one DDS hop more than the controller sees).
// --timer-only runs the controller with cycle_on_points:=false (the 20 Hz timer alone).
// Usage: amr_bench_control_latency [--scans N (600)] [--timer-only] [--aligned-odometry]
//        (--free-odometry: the default, accepted as before)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "amr/tf_ros/transform_broadcaster.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using amr::test::ChildProcess;

constexpr int kRays = 360;
constexpr double kScanTimeS = 0.1;
// About 10 Hz each, as two motor-driven lidars: not a multiple of the odometry's or the
// controller's period, so the phases between them drift through every value over a run.
constexpr std::int64_t kFrontPeriodNs = 100'300'000;
constexpr std::int64_t kRearPeriodNs = 99'600'000;
constexpr std::int64_t kOdomPeriodNs = 20'000'000;
constexpr std::int64_t kMatchToleranceNs = 1'000'000;  // the fusion rounds the last ray's time

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}
std::string source(const std::string& rel) {
  return amr::test::sourceDir() + "/" + rel;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Figures {
  double median_ms = NAN, p99_ms = NAN, max_ms = NAN;
};

Figures figures(std::vector<double> ms) {
  if (ms.empty()) return {};
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(ms.size()))) - 1;
    return ms[std::min(i, ms.size() - 1)];
  };
  return {at(0.5), at(0.99), ms.back()};
}

class Bench {
 public:
  explicit Bench(bool free_odometry) : free_odometry_(free_odometry) {
    amr::NodeOptions o;
    o.name = amr::test::unique("latency_bench");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<amr::Node>(o);
    tf_ = std::make_unique<amr::tf_ros::TransformBroadcaster>(*node);
    odom_pub_ = node->createPublisher(amr::topics::kOdometryFiltered);
    plan_pub_ = node->createPublisher(amr::topics::kPlan);
    front_pub_ = node->createPublisher(amr::topics::kScanFront);
    rear_pub_ = node->createPublisher(amr::topics::kScanRear);
    cmd_sub_ = node->createSubscription(
        amr::topics::kCmdVel,
        [this](const amr::msg::Twist&, const amr::dds::SampleInfo&) { last_cmd_ = Clock::now(); });
    points_sub_ = node->createSubscription(
        amr::topics::kScanPoints,
        [this](const amr::msg::PointCloud2& m, const amr::dds::SampleInfo&) { onPoints(m); });
    status_sub_ = node->createSubscription(
        amr::topics::kControllerStatus,
        [this](const amr::msg::ControllerStatus& m, const amr::dds::SampleInfo&) { onStatus(m); });
    for (int i = 0; i < kRays; ++i) {
      // The front lidar sees the obstacle within +-11 degrees of its forward axis.
      const double a = -M_PI + 2.0 * M_PI * i / kRays;
      front_ranges_.push_back(std::abs(a) < 0.2 ? 1.0F : 3.0F);
      rear_ranges_.push_back(3.0F);
    }
  }

  bool matched() const {
    return odom_pub_->matchedCount() > 0 && plan_pub_->matchedCount() > 0 &&
           front_pub_->matchedCount() > 0 && rear_pub_->matchedCount() > 0 &&
           status_sub_->publisherCount() > 0 && cmd_sub_->publisherCount() > 0 &&
           points_sub_->publisherCount() > 0;
  }

  void sendOdometry(std::int64_t stamp_ns) {
    amr::tf::StampedTransform t{"odom", "base_footprint", amr::tf::TimePoint(stamp_ns),
                                amr::geometry::Transform3::identity()};
    tf_->send(t);
    amr::msg::Odometry m{};
    m.header.stamp = amr::toTimeMsg(stamp_ns);
    amr::dds::borrow(m.header.frame_id, odom_);
    amr::dds::borrow(m.child_frame_id, base_);
    m.pose.pose.orientation.w = 1.0;
    odom_pub_->publish(m);
  }

  void sendPlan() {
    poses_.clear();
    for (int i = 0; i <= 100; ++i) {
      amr::msg::PoseStamped p{};
      amr::dds::borrow(p.header.frame_id, odom_);
      p.pose.position.x = 0.1 * i;
      p.pose.orientation.w = 1.0;
      poses_.push_back(p);
    }
    amr::msg::Path m{};
    m.header.stamp = node->now();
    amr::dds::borrow(m.header.frame_id, odom_);
    amr::dds::borrow(m.poses, poses_.data(), poses_.size());
    plan_pub_->publish(m);
  }

  // A scan whose last ray is now; `measure`: its latency is recorded.
  void sendScan(bool front, bool measure) {
    const std::int64_t now = node->nowNs();
    const auto increment = static_cast<float>(kScanTimeS / kRays);
    const std::int64_t end = now;
    const std::int64_t stamp =
        end - std::llround(static_cast<double>(increment) * (kRays - 1) * 1e9);
    if (!free_odometry_) sendOdometry(end);
    amr::msg::LaserScan m{};
    m.header.stamp = amr::toTimeMsg(stamp);
    amr::dds::borrow(m.header.frame_id, front ? front_frame_ : rear_frame_);
    m.angle_min = static_cast<float>(-M_PI);
    m.angle_increment = static_cast<float>(2.0 * M_PI / kRays);
    m.angle_max = m.angle_min + m.angle_increment * (kRays - 1);
    m.time_increment = increment;
    m.scan_time = static_cast<float>(kScanTimeS);
    m.range_min = 0.15F;
    m.range_max = 12.0F;
    amr::dds::borrow(m.ranges, front ? front_ranges_ : rear_ranges_);
    const auto sent = Clock::now();
    (front ? front_pub_ : rear_pub_)->publish(m);
    if (measure) {
      pending_[end] = sent;
      pending_points_[end] = sent;
    }
    ++sent_;
  }

  // Plays the drivers for `scans` scans (both lidars together) after a warm-up.
  void run(int scans, std::chrono::milliseconds warmup) {
    const std::int64_t start = node->nowNs();
    std::int64_t next_odom = start, next_front = start + 1'000'000,
                 next_rear = start + kRearPeriodNs / 2;
    const std::int64_t measure_from = start + std::chrono::nanoseconds(warmup).count();
    // The last scans' cycles come within the tail (odometry goes on: the fusion may wait for it).
    const std::int64_t tail_ns = 500'000'000;
    std::int64_t stop = std::numeric_limits<std::int64_t>::max();
    int measured = 0;
    while (node->nowNs() < stop) {
      const std::int64_t now = node->nowNs();
      if (now >= next_odom) {
        sendOdometry(now);
        next_odom += kOdomPeriodNs;
      }
      if (measured >= scans && stop == std::numeric_limits<std::int64_t>::max()) {
        stop = now + tail_ns;
        next_front = next_rear = stop;
      }
      for (const bool front : {true, false}) {
        std::int64_t& next = front ? next_front : next_rear;
        if (now < next || measured >= scans) continue;
        const bool measure = now >= measure_from;
        sendScan(front, measure);
        measured += measure ? 1 : 0;
        next += front ? kFrontPeriodNs : kRearPeriodNs;
      }
      const std::int64_t wake = std::min({next_odom, next_front, next_rear, stop});
      node->spinOnce(std::chrono::nanoseconds(std::max<std::int64_t>(0, wake - node->nowNs())));
    }
  }

  std::unique_ptr<amr::Node> node;
  std::vector<double> status_ms, cmd_ms, points_ms;
  std::size_t measured() const { return status_ms.size() + pending_.size(); }
  std::size_t unmatched() const { return pending_.size(); }
  std::uint64_t sent() const { return sent_; }

 private:
  // The fusion's output as this process receives it: the first part of the path.
  void onPoints(const amr::msg::PointCloud2& m) {
    const auto received = Clock::now();
    const auto end =
        pending_points_.upper_bound(amr::toNanoseconds(m.header.stamp) + kMatchToleranceNs);
    for (auto it = pending_points_.begin(); it != end; ++it)
      points_ms.push_back(std::chrono::duration<double, std::milli>(received - it->second).count());
    pending_points_.erase(pending_points_.begin(), end);
  }

  void onStatus(const amr::msg::ControllerStatus& m) {
    const auto received = Clock::now();
    // A merged cloud holds the newest scan of each lidar and carries the newest one's stamp: a
    // cycle with points up to this stamp answers every scan not answered before.
    const std::int64_t stamp = amr::toNanoseconds(m.points_stamp);
    const auto end = pending_.upper_bound(stamp + kMatchToleranceNs);
    for (auto it = pending_.begin(); it != end; ++it) {
      status_ms.push_back(std::chrono::duration<double, std::milli>(received - it->second).count());
      if (last_cmd_ > it->second)
        cmd_ms.push_back(std::chrono::duration<double, std::milli>(last_cmd_ - it->second).count());
    }
    pending_.erase(pending_.begin(), end);
  }

  bool free_odometry_;
  std::string odom_ = "odom", base_ = "base_footprint";
  std::string front_frame_ = "lidar_front", rear_frame_ = "lidar_rear";
  std::vector<float> front_ranges_, rear_ranges_;
  std::vector<amr::msg::PoseStamped> poses_;
  std::map<std::int64_t, Clock::time_point> pending_;         // last ray's stamp -> sent
  std::map<std::int64_t, Clock::time_point> pending_points_;  // ... until /scan_points came
  Clock::time_point last_cmd_{};
  std::uint64_t sent_ = 0;
  std::unique_ptr<amr::tf_ros::TransformBroadcaster> tf_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Odometry>> odom_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::Path>> plan_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::LaserScan>> front_pub_;
  std::shared_ptr<amr::dds::Publisher<amr::msg::LaserScan>> rear_pub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Twist>> cmd_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::ControllerStatus>> status_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::PointCloud2>> points_sub_;
};

}  // namespace

int main(int argc, char** argv) {
  int scans = 600;
  bool timer_only = false, free_odometry = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scans" && i + 1 < argc) {
      scans = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--timer-only") {
      timer_only = true;
    } else if (a == "--free-odometry") {
      free_odometry = true;
    } else if (a == "--aligned-odometry") {
      free_odometry = false;
    } else {
      std::fprintf(stderr, "usage: %s [--scans N] [--timer-only] [--aligned-odometry]\n", argv[0]);
      return 2;
    }
  }
  Bench bench(free_odometry);  // the domain first: the children inherit ROS_DOMAIN_ID
  ChildProcess rsp(bin("amr_robot_state_publisher"),
                   {"--name", "robot_state_publisher", "--params-file",
                    source("config/params/sim.yaml"), "--param", "use_sim_time:=false"});
  ChildProcess fusion(bin("amr_scan_fusion"),
                      {"--name", "scan_fusion", "--params-file",
                       source("config/params/scan_fusion.yaml"), "--param", "depth_topics:=[]",
                       "--param", "camera_info_topics:=[]", "--param", "camera_frames:=[]"});
  ChildProcess controller(
      bin("amr_controller"),
      {"--name", "controller", "--params-file", source("config/params/controller.yaml"), "--param",
       std::string("cycle_on_points:=") + (timer_only ? "false" : "true")});
  const auto outputs = [&] {
    return "--- robot_state_publisher\n" + rsp.output() + "--- scan_fusion\n" + fusion.output() +
           "--- controller\n" + controller.output();
  };
  const auto deadline = Clock::now() + 20s;
  while (!bench.matched() && Clock::now() < deadline)
    bench.node->spinOnce(10ms);
  if (!bench.matched()) {
    std::fprintf(stderr, "the processes did not come up\n%s", outputs().c_str());
    return 1;
  }
  bench.sendPlan();
  const std::string load_before = loadAverage();
  bench.run(scans, 2000ms);
  const std::string load_after = loadAverage();
  for (auto* p : {&rsp, &fusion, &controller}) {
    if (p->wait(0ms).has_value()) {
      std::fprintf(stderr, "a process ended\n%s", outputs().c_str());
      return 1;
    }
  }
  const Figures st = figures(bench.status_ms);
  const Figures cmd = figures(bench.cmd_ms);
  const Figures pts = figures(bench.points_ms);
  std::printf("amr_bench_control_latency: scan published -> controller cycle that used it\n");
  std::printf("controller: %s; odometry: %s\n",
              timer_only ? "20 Hz timer only (cycle_on_points false)"
                         : "20 Hz timer + a cycle on fresh points",
              free_odometry ? "free 50 Hz" : "a sample at each scan's last ray");
  std::printf("scans measured %zu (after a 2 s warm-up), unmatched %zu\n", bench.measured(),
              bench.unmatched());
  std::printf("%-22s %10s %10s %10s %8s\n", "", "median ms", "p99 ms", "max ms", "n");
  std::printf("%-22s %10.2f %10.2f %10.2f %8zu\n", "controller/status", st.median_ms, st.p99_ms,
              st.max_ms, bench.status_ms.size());
  std::printf("%-22s %10.2f %10.2f %10.2f %8zu\n", "/cmd_vel", cmd.median_ms, cmd.p99_ms,
              cmd.max_ms, bench.cmd_ms.size());
  std::printf("%-22s %10.2f %10.2f %10.2f %8zu\n", "/scan_points (fusion)", pts.median_ms,
              pts.p99_ms, pts.max_ms, bench.points_ms.size());
  std::printf("load average before %s, after %s\n", load_before.c_str(), load_after.c_str());
  return 0;
}
