// Every catalogue topic against ROS 2's QoS profiles, in-process: our reader must match the
// writers ROS 2 nodes create, and our writer the readers of ROS 2's usual tools. DDS decides
// matching (request/offered), so a writer's matched count is the verdict. The independent proof,
// with a peer on the Cyclone C API alone, is tests/interop.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "amr/msg/reflection.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/topics.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::dds::Durability;
using amr::dds::History;
using amr::dds::Qos;
using amr::dds::Reliability;

// ROS 2's profiles (rmw/qos_profiles.h, rclcpp/qos.hpp), as a ROS 2 node puts them on the wire.
Qos rosDefault() {  // rmw_qos_profile_default: reliable, volatile, keep last 10, infinite lease
  return Qos{Reliability::Reliable, Durability::Volatile, History::KeepLast, 10, {}, {}, {}};
}
Qos rosSensorData() {  // rmw_qos_profile_sensor_data: best effort, volatile, keep last 5
  return Qos{Reliability::BestEffort, Durability::Volatile, History::KeepLast, 5, {}, {}, {}};
}
Qos rosLatched() {  // transient local, reliable, keep last 1 (map_server, RViz map display)
  return Qos{Reliability::Reliable, Durability::TransientLocal, History::KeepLast, 1, {}, {}, {}};
}
Qos rosClock() {  // rclcpp::ClockQoS: best effort, keep last 1 (Gazebo's /clock)
  return Qos{Reliability::BestEffort, Durability::Volatile, History::KeepLast, 1, {}, {}, {}};
}

struct Expectation {
  std::vector<std::string> writers;  // ROS 2 writer profiles our reader must match
  std::vector<std::string> readers;  // ROS 2 reader profiles our writer must match
};

// The promise of docs/topics.md, topic by topic.
std::map<std::string, Expectation> expectations() {
  const Expectation sensor{{"default", "sensor_data"}, {"default", "sensor_data"}};
  // Images are best effort on both sides (a reliable image writer could block the camera).
  const Expectation image{{"default", "sensor_data"}, {"sensor_data"}};
  const Expectation state{{"default"}, {"default", "sensor_data"}};
  const Expectation latched{{"latched"}, {"latched", "default", "sensor_data"}};
  return {
      {"scan_front", sensor},
      {"scan_rear", sensor},
      {"scan", sensor},
      {"scan_points", sensor},
      {"imu", sensor},
      {"camera_front/depth/image_rect_raw", image},
      {"camera_front/depth/camera_info", sensor},
      {"camera_rear/depth/image_rect_raw", image},
      {"camera_rear/depth/camera_info", sensor},
      {"odom", state},
      {"odometry/filtered", state},
      {"joint_states", sensor},
      {"tf", state},
      {"tf_static", latched},
      {"base_state", state},
      {"diagnostics", state},
      {"base/clear_errors", state},
      {"cmd_vel", state},
      {"map", latched},
      // Nav2 AMCL publishes /amcl_pose reliable, transient local, keep last 1; RViz's
      // "2D Pose Estimate" tool publishes /initialpose reliable, volatile, keep last 1.
      {"amcl_pose", latched},
      {"initialpose", state},
      // Nav2's Costmap2DPublisher: the costmap and its updates reliable, transient local, keep
      // last 1 (RViz's map display subscribes to both).
      {"global_costmap/costmap", latched},
      {"global_costmap/costmap_updates", latched},
      {"local_costmap/costmap", latched},
      {"local_costmap/costmap_updates", latched},
      {"local_costmap/clear", state},
      {"plan", state},
      // RViz's "2D Goal Pose" tool publishes /goal_pose reliable, volatile, keep last 10.
      {"goal_pose", state},
      {"planner/goal", state},
      {"planner/status", latched},
      {"tracked_obstacles", state},
      {"controller/status", state},
      {"controller/enable", latched},
      {"navigate/goal", state},
      {"navigate/cancel", state},
      {"navigate/status", latched},
      {"clock", {{"default", "clock"}, {"default", "clock"}}},
      {"sim/ground_truth", state},
      {"sim/obstacles", state},
      {"sim/events", latched},
  };
}

Qos rosProfile(const std::string& name) {
  if (name == "default") return rosDefault();
  if (name == "sensor_data") return rosSensorData();
  if (name == "latched") return rosLatched();
  if (name == "clock") return rosClock();
  ADD_FAILURE() << "unknown profile " << name;
  return rosDefault();
}

class QosMatching : public ::testing::Test {
 protected:
  QosMatching() {
    amr::NodeOptions o;
    o.name = amr::test::unique("qos_matching");
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node_ = std::make_unique<amr::Node>(o);
  }

  // True when a writer with `writer_qos` and a reader with `reader_qos` match on a fresh topic.
  bool matches(const amr::topics::CatalogueEntry& e, const Qos& writer_qos, const Qos& reader_qos,
               std::chrono::milliseconds wait = 2s) {
    const auto* type = amr::msg::findType(e.ros_type);
    if (type == nullptr) {
      ADD_FAILURE() << "no type " << e.ros_type;
      return false;
    }
    const std::string topic = "/qos_" + std::to_string(next_++) + "/" + std::string(e.name);
    auto sub = node_->createRawSubscription(type->descriptor, topic, reader_qos,
                                            [](const void*, const amr::dds::SampleInfo&) {});
    amr::dds::PublisherBase pub(node_->participant(), type->descriptor, amr::toDdsTopicName(topic),
                                writer_qos);
    return pub.waitForMatched(1, wait);
  }

  std::unique_ptr<amr::Node> node_;
  int next_ = 0;
};

TEST_F(QosMatching, EveryCatalogueTopicHasAnExpectation) {
  const auto exp = expectations();
  std::set<std::string> names;
  for (const auto& e : amr::topics::catalogue()) {
    EXPECT_TRUE(names.insert(std::string(e.name)).second) << "listed twice: " << e.name;
    EXPECT_TRUE(exp.count(std::string(e.name))) << "no ROS 2 expectation for " << e.name;
  }
  EXPECT_EQ(names.size(), exp.size());
}

TEST_F(QosMatching, OurReadersMatchRos2Writers) {
  const auto exp = expectations();
  for (const auto& e : amr::topics::catalogue()) {
    const auto it = exp.find(std::string(e.name));
    if (it == exp.end()) continue;
    for (const auto& profile : it->second.writers) {
      EXPECT_TRUE(matches(e, rosProfile(profile), e.qos.reader))
          << "ROS 2 " << profile << " writer on /" << e.name << " does not match our reader ("
          << amr::dds::describe(e.qos.reader) << ")";
    }
  }
}

TEST_F(QosMatching, OurWritersMatchRos2ToolReaders) {
  const auto exp = expectations();
  for (const auto& e : amr::topics::catalogue()) {
    const auto it = exp.find(std::string(e.name));
    if (it == exp.end()) continue;
    for (const auto& profile : it->second.readers) {
      EXPECT_TRUE(matches(e, e.qos.writer, rosProfile(profile)))
          << "our writer on /" << e.name << " (" << amr::dds::describe(e.qos.writer)
          << ") does not match a ROS 2 " << profile << " reader";
    }
  }
}

TEST_F(QosMatching, OurWritersMatchOurReaders) {
  for (const auto& e : amr::topics::catalogue()) {
    EXPECT_TRUE(matches(e, e.qos.writer, e.qos.reader)) << "/" << e.name;
  }
}

// The check itself can fail: these pairs are incompatible in DDS and must not match.
TEST_F(QosMatching, IncompatiblePairsDoNotMatch) {
  const auto& e = *amr::topics::findInCatalogue("/cmd_vel");
  // The QoS the command reader used to request: a 0.5 s lease, which a default writer
  // (infinite lease) does not offer.
  Qos lease_reader = amr::dds::qos::command({}, amr::topics::kCommandLease);
  EXPECT_FALSE(matches(e, rosDefault(), lease_reader, 500ms));
  EXPECT_FALSE(
      matches(e, rosSensorData(), rosDefault(), 500ms));  // best effort offered, reliable asked
  EXPECT_FALSE(matches(e, rosDefault(), rosLatched(), 500ms));  // volatile offered, TL asked
}

// Our command writers still offer the lease, so a receiver notices a dead commander.
TEST_F(QosMatching, CommandWritersOfferTheLeaseReadersRequestNone) {
  EXPECT_EQ(amr::topics::kCmdVel.qos.writer.liveliness_lease,
            std::chrono::nanoseconds(amr::topics::kCommandLease));
  EXPECT_FALSE(amr::topics::kCmdVel.qos.reader.liveliness_lease.has_value());
  EXPECT_EQ(amr::topics::kCmdVel.qos.reader.depth, 1);
}

}  // namespace
