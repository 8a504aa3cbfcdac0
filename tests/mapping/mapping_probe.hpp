// What the mapping tests see of the graph: /map, /amcl_pose, map -> odom on /tf, the node's
// /diagnostics, /sim/ground_truth; and what they inject: /clock, odom -> base_footprint, /scan,
// /scan_points, /initialpose. A small asymmetric room map, written as Nav2 YAML + PGM, with a ray
// caster for synthetic scans in it.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "amr/tf_ros/conversions.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace amr::test::mapping {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline double yawOf(const msg::Quaternion& q) {
  return tf_ros::yawFromQuaternionMsg(q);
}
inline double wrap(double a) {
  return std::remainder(a, 2.0 * std::numbers::pi);
}

struct Pose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};
inline Pose compose(const Pose& a, const Pose& b) {
  return {a.x + std::cos(a.yaw) * b.x - std::sin(a.yaw) * b.y,
          a.y + std::sin(a.yaw) * b.x + std::cos(a.yaw) * b.y, wrap(a.yaw + b.yaw)};
}
inline Pose inverse(const Pose& p) {
  return {-std::cos(p.yaw) * p.x - std::sin(p.yaw) * p.y,
          std::sin(p.yaw) * p.x - std::cos(p.yaw) * p.y, wrap(-p.yaw)};
}

// A 6 m x 4 m room (inner faces at x 0.05 .. 5.95, y 0.05 .. 3.95), a box inside and a stub on
// the north wall so no pose has a mirror twin; 0.05 m cells, origin (-0.5, -0.5), unknown outside.
struct Room {
  static constexpr int kWidth = 140;
  static constexpr int kHeight = 100;
  static constexpr double kRes = 0.05;
  static constexpr double kOriginX = -0.5;
  static constexpr double kOriginY = -0.5;
  // 0 free, 100 occupied, -1 unknown; row 0 at the bottom.
  std::vector<int> cells = std::vector<int>(static_cast<std::size_t>(kWidth) * kHeight, -1);

  Room() {
    for (int j = 10; j <= 89; ++j) {
      for (int i = 10; i <= 129; ++i) {
        const bool wall = i == 10 || i == 129 || j == 10 || j == 89;
        const bool box = i >= 90 && i < 100 && j >= 30 && j < 50;  // x 4.0-4.5, y 1.0-2.0
        const bool stub = i >= 30 && i < 36 && j >= 70 && j < 89;  // x 1.0-1.3, y 3.0-3.95
        at(i, j) = (wall || box || stub) ? 100 : 0;
      }
    }
  }
  int& at(int i, int j) { return cells[static_cast<std::size_t>(j) * kWidth + i]; }
  int value(double x, double y) const {
    const int i = static_cast<int>(std::floor((x - kOriginX) / kRes));
    const int j = static_cast<int>(std::floor((y - kOriginY) / kRes));
    if (i < 0 || j < 0 || i >= kWidth || j >= kHeight) return -1;
    return cells[static_cast<std::size_t>(j) * kWidth + i];
  }

  // Writes `<base>.yaml` and `<base>.pgm` (Nav2 map_server trinary).
  void write(const std::string& base) const {
    std::ofstream pgm(base + ".pgm", std::ios::binary);
    pgm << "P5\n" << kWidth << " " << kHeight << "\n255\n";
    for (int j = kHeight - 1; j >= 0; --j) {
      for (int i = 0; i < kWidth; ++i) {
        const int v = cells[static_cast<std::size_t>(j) * kWidth + i];
        pgm.put(static_cast<char>(v == 100 ? 0 : v == 0 ? 254 : 205));
      }
    }
    const std::string image = base.substr(base.find_last_of('/') + 1) + ".pgm";
    std::ofstream yaml(base + ".yaml");
    yaml << "image: " << image << "\nresolution: 0.05\norigin: [-0.5, -0.5, 0.0]\nnegate: 0\n"
         << "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n";
  }

  // 360 rays from `pose` (ray i at -pi + (i + 0.5) deg), +inf beyond 12 m.
  std::vector<float> scan(const Pose& pose) const {
    std::vector<float> ranges(360);
    for (int i = 0; i < 360; ++i) {
      const double a = pose.yaw - std::numbers::pi + (i + 0.5) * std::numbers::pi / 180.0;
      float r = INFINITY;
      for (double d = 0.0; d < 12.0; d += 0.005) {
        if (value(pose.x + d * std::cos(a), pose.y + d * std::sin(a)) == 100) {
          r = static_cast<float>(d);
          break;
        }
      }
      ranges[static_cast<std::size_t>(i)] = r;
    }
    return ranges;
  }
};

using Status = amr::test::DiagnosticCopy;

struct StampedPose {
  std::int64_t stamp_ns = 0;
  Pose pose;
  double cov_xx = 0.0, cov_yy = 0.0;
};

class Probe {
 public:
  Probe() {
    NodeOptions o;
    o.name = unique("mapping_probe");
    o.domain_id = useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<Node>(o);
    map_sub_ = node->createSubscription(
        topics::kMap, [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) {
          ++maps;
          map_frame = std::string(dds::view(m.header.frame_id));
          map_width = m.info.width;
          map_height = m.info.height;
          map_resolution = m.info.resolution;
          map_origin = {m.info.origin.position.x, m.info.origin.position.y,
                        yawOf(m.info.origin.orientation)};
          const auto d = dds::view(m.data);
          map_data.assign(d.begin(), d.end());
        });
    pose_sub_ = node->createSubscription(
        topics::kAmclPose, [this](const msg::PoseWithCovarianceStamped& m, const dds::SampleInfo&) {
          pose_frame = std::string(dds::view(m.header.frame_id));
          poses.push_back(
              {toNanoseconds(m.header.stamp),
               {m.pose.pose.position.x, m.pose.pose.position.y, yawOf(m.pose.pose.orientation)},
               m.pose.covariance[0],
               m.pose.covariance[7]});
        });
    tf_sub_ = node->createSubscription(topics::kTf, [this](const msg::TFMessage& m,
                                                           const dds::SampleInfo&) {
      for (const auto& t : dds::view(m.transforms)) {
        if (dds::view(t.header.frame_id) != "map" || dds::view(t.child_frame_id) != "odom")
          continue;
        map_to_odom.push_back(
            {toNanoseconds(t.header.stamp),
             {t.transform.translation.x, t.transform.translation.y, yawOf(t.transform.rotation)}});
      }
    });
    diag_sub_ = node->createSubscription(
        topics::kDiagnostics, [this](const msg::DiagnosticArray& a, const dds::SampleInfo&) {
          forEachStatus(a, "mapping: ", [this](const std::string& task, Status s) {
            statuses[task] = std::move(s);
          });
        });
    truth_sub_ = node->createSubscription(
        topics::kSimGroundTruth, [this](const msg::Odometry& m, const dds::SampleInfo&) {
          truth[toNanoseconds(m.header.stamp)] = {m.pose.pose.position.x, m.pose.pose.position.y,
                                                  yawOf(m.pose.pose.orientation)};
        });
    clock_pub_ = node->createPublisher(topics::kClock);
    tf_pub_ = node->createPublisher(topics::kTf);
    scan_pub_ = node->createPublisher(topics::kScan);
    points_pub_ = node->createPublisher(topics::kScanPoints);
    initial_pub_ = node->createPublisher(topics::kInitialPose);
    cmd_pub_ = node->createPublisher(topics::kCmdVel);
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }

  void sendClock(std::int64_t t_ns) {
    msg::Clock c{};
    c.clock = toTimeMsg(t_ns);
    clock_pub_->publish(c);
  }
  void sendOdomTf(std::int64_t t_ns, const Pose& odom_base) {
    msg::TransformStamped t{};
    t.header.stamp = toTimeMsg(t_ns);
    dds::borrow(t.header.frame_id, odom_);
    dds::borrow(t.child_frame_id, base_);
    t.transform.translation.x = odom_base.x;
    t.transform.translation.y = odom_base.y;
    t.transform.rotation.z = std::sin(odom_base.yaw / 2.0);
    t.transform.rotation.w = std::cos(odom_base.yaw / 2.0);
    msg::TFMessage m{};
    dds::borrow(m.transforms, &t, 1);
    tf_pub_->publish(m);
  }
  void sendScan(std::int64_t t_ns, std::vector<float>& ranges, const std::string& frame) {
    msg::LaserScan s{};
    s.header.stamp = toTimeMsg(t_ns);
    dds::borrow(s.header.frame_id, frame);
    s.angle_increment = static_cast<float>(std::numbers::pi / 180.0);
    s.angle_min = static_cast<float>(-std::numbers::pi + std::numbers::pi / 360.0);
    s.angle_max = s.angle_min + 359.0F * s.angle_increment;
    s.range_min = 0.1F;
    s.range_max = 12.0F;
    dds::borrow(s.ranges, ranges);
    scan_pub_->publish(s);
  }
  // /scan_points: points {x, y, z} in base_footprint, laid out as 16 bytes (intensity, z, x, y)
  // so the node must find the fields by name. A NaN x is sent as is.
  void sendPoints(std::int64_t t_ns, const std::vector<std::array<float, 3>>& xyz) {
    cloud_bytes_.assign(xyz.size() * 16, 0);
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      const float v[4] = {1.0F, xyz[i][2], xyz[i][0], xyz[i][1]};
      std::memcpy(cloud_bytes_.data() + i * 16, v, sizeof(v));
    }
    static const std::string kNames[4] = {"intensity", "z", "x", "y"};
    for (int i = 0; i < 4; ++i) {
      cloud_fields_[i] = msg::PointField{};
      dds::borrow(cloud_fields_[i].name, kNames[i]);
      cloud_fields_[i].offset = static_cast<std::uint32_t>(4 * i);
      cloud_fields_[i].datatype = msg::PointFieldConstants::FLOAT32;
      cloud_fields_[i].count = 1;
    }
    msg::PointCloud2 m{};
    m.header.stamp = toTimeMsg(t_ns);
    dds::borrow(m.header.frame_id, base_);
    m.height = 1;
    m.width = static_cast<std::uint32_t>(xyz.size());
    dds::borrow(m.fields, cloud_fields_.data(), cloud_fields_.size());
    m.point_step = 16;
    m.row_step = m.width * 16;
    m.is_dense = false;
    dds::borrow(m.data, cloud_bytes_);
    points_pub_->publish(m);
  }
  void sendInitialPose(const Pose& p, double std_xy, double std_yaw, std::int64_t t_ns) {
    msg::PoseWithCovarianceStamped m{};
    m.header.stamp = toTimeMsg(t_ns);
    dds::borrow(m.header.frame_id, map_);
    m.pose.pose.position.x = p.x;
    m.pose.pose.position.y = p.y;
    m.pose.pose.orientation.z = std::sin(p.yaw / 2.0);
    m.pose.pose.orientation.w = std::cos(p.yaw / 2.0);
    m.pose.covariance[0] = std_xy * std_xy;
    m.pose.covariance[7] = std_xy * std_xy;
    m.pose.covariance[35] = std_yaw * std_yaw;
    initial_pub_->publish(m);
  }
  void sendCmd(double vx) {
    msg::Twist t{};
    t.linear.x = vx;
    cmd_pub_->publish(t);
  }

  const Status* status(const std::string& name) const {
    const auto it = statuses.find(name);
    return it == statuses.end() ? nullptr : &it->second;
  }
  long long counter(const std::string& status_name, const std::string& key) const {
    const Status* s = status(status_name);
    return s == nullptr ? -1 : s->counter(key);
  }
  // The ground truth nearest `stamp_ns` (within 30 ms), if any.
  std::optional<Pose> truthAt(std::int64_t stamp_ns) const {
    auto it = truth.lower_bound(stamp_ns - 30'000'000);
    std::optional<Pose> best;
    std::int64_t best_dt = 30'000'001;
    for (; it != truth.end() && it->first <= stamp_ns + 30'000'000; ++it) {
      const std::int64_t dt = std::llabs(it->first - stamp_ns);
      if (dt < best_dt) {
        best_dt = dt;
        best = it->second;
      }
    }
    return best;
  }

  std::unique_ptr<Node> node;
  std::size_t maps = 0;
  std::string map_frame;
  std::uint32_t map_width = 0, map_height = 0;
  float map_resolution = 0.0F;
  Pose map_origin;
  std::vector<std::int8_t> map_data;
  std::string pose_frame;
  std::vector<StampedPose> poses;
  std::vector<StampedPose> map_to_odom;
  std::map<std::string, Status> statuses;  // "input /scan", "odometry", ...
  std::map<std::int64_t, Pose> truth;

 private:
  std::string odom_ = "odom", base_ = "base_footprint", map_ = "map";
  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> map_sub_;
  std::shared_ptr<dds::Subscription<msg::PoseWithCovarianceStamped>> pose_sub_;
  std::shared_ptr<dds::Subscription<msg::TFMessage>> tf_sub_;
  std::shared_ptr<dds::Subscription<msg::DiagnosticArray>> diag_sub_;
  std::shared_ptr<dds::Subscription<msg::Odometry>> truth_sub_;
  std::shared_ptr<dds::Publisher<msg::Clock>> clock_pub_;
  std::shared_ptr<dds::Publisher<msg::TFMessage>> tf_pub_;
  std::shared_ptr<dds::Publisher<msg::LaserScan>> scan_pub_;
  std::shared_ptr<dds::Publisher<msg::PointCloud2>> points_pub_;
  std::vector<std::uint8_t> cloud_bytes_;
  std::array<msg::PointField, 4> cloud_fields_{};
  std::shared_ptr<dds::Publisher<msg::PoseWithCovarianceStamped>> initial_pub_;
  std::shared_ptr<dds::Publisher<msg::Twist>> cmd_pub_;
};

}  // namespace amr::test::mapping
