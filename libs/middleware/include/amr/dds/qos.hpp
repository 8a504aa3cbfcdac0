// QoS as plain values, and the project's profiles. Every topic's QoS comes from one of these.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace amr::dds {

using Duration = std::chrono::nanoseconds;

enum class Reliability : uint8_t { BestEffort, Reliable };
enum class Durability : uint8_t { Volatile, TransientLocal };
enum class History : uint8_t { KeepLast, KeepAll };

struct Qos {
  Reliability reliability = Reliability::Reliable;
  Durability durability = Durability::Volatile;
  History history = History::KeepLast;
  int32_t depth = 10;
  std::optional<Duration> deadline;          // both sides; reader's must be >= writer's
  std::optional<Duration> liveliness_lease;  // AUTOMATIC liveliness with this lease
  std::optional<Duration> lifespan;          // samples older than this are dropped

  Qos& withDepth(int32_t d) { return depth = d, *this; }
  Qos& withDeadline(Duration d) { return deadline = d, *this; }
  Qos& withLiveliness(Duration lease) { return liveliness_lease = lease, *this; }
  Qos& withLifespan(Duration d) { return lifespan = d, *this; }
  bool operator==(const Qos&) const = default;
};

std::string describe(const Qos& qos);

namespace qos {

// High-rate sensor data: best effort, keep last `depth`. Late or lost samples are not resent.
inline Qos sensor(int32_t depth = 5) {
  return Qos{Reliability::BestEffort, Durability::Volatile, History::KeepLast, depth, {}, {}, {}};
}

// Commands (cmd_vel): reliable, keep last 1 so a stale queue never replays. Deadline and
// liveliness let the receiver detect a lost commander.
inline Qos command(std::optional<Duration> deadline = {},
                   std::optional<Duration> liveliness_lease = {}) {
  return Qos{Reliability::Reliable,
             Durability::Volatile,
             History::KeepLast,
             1,
             deadline,
             liveliness_lease,
             {}};
}

// State and events (odometry, status, diagnostics): reliable, keep last `depth`.
inline Qos state(int32_t depth = 10) {
  return Qos{Reliability::Reliable, Durability::Volatile, History::KeepLast, depth, {}, {}, {}};
}

// Latched: reliable, transient-local, keep last 1 (maps, static transforms, goals). A late
// subscriber gets the last sample as long as the writer lives.
inline Qos latched(int32_t depth = 1) {
  return Qos{
      Reliability::Reliable, Durability::TransientLocal, History::KeepLast, depth, {}, {}, {}};
}

}  // namespace qos

// What our writers offer and our readers request on one topic. DDS matches a pair when the
// writer offers at least what the reader requests (reliability, durability, deadline,
// liveliness). So writers offer the strongest QoS a ROS 2 tool may ask for and readers
// request the weakest that still does the job: both then match ROS 2 peers (docs/topics.md).
struct TopicQos {
  Qos writer;
  Qos reader;
  bool operator==(const TopicQos&) const = default;
};

namespace profile {

// Sensors: readers are best effort (a late scan is worthless; matches SensorDataQoS and default
// writers alike), writers reliable so that default-QoS readers (`ros2 topic echo`) match too.
// Best-effort readers get no resends. A reliable writer blocks (up to the 100 ms max blocking
// time) once a slow reliable reader leaves more unacknowledged bytes than Cyclone's WhcHigh
// (500 kB): depth x sample size stays far below that for scans, IMU and camera_info.
inline TopicQos sensor(int32_t depth = 5) {
  return {qos::state(depth), qos::sensor(depth)};
}

// Images: best effort both ways. Two 848x480 depth frames are 1.6 MB: a reliable writer would
// block the camera's executor behind one slow reliable reader (an echo over Wi-Fi). RViz and
// image tools subscribe images best effort; `ros2 topic echo` adapts to the writers.
inline TopicQos image(int32_t depth = 2) {
  return {qos::sensor(depth), qos::sensor(depth)};
}

// Commands: keep last 1 both ways. Our writers offer a liveliness lease so that a receiver
// learns of a dead commander; readers request none (infinite), which matches ROS 2 default-QoS
// writers and still reports liveliness changes of writers that offer a finite lease.
inline TopicQos command(std::optional<Duration> writer_lease = {}) {
  return {qos::command({}, writer_lease), qos::command()};
}

// State and events: reliable, volatile both ways (ROS 2 default QoS).
inline TopicQos state(int32_t depth = 10) {
  return {qos::state(depth), qos::state(depth)};
}

// Latched: reliable, transient local both ways, as ROS 2 latched topics (map_server,
// robot_state_publisher). A volatile reader would miss the one sample published at start.
inline TopicQos latched(int32_t depth = 1) {
  return {qos::latched(depth), qos::latched(depth)};
}

// Simulated time: the reader is best effort keep last 1 (rclcpp's ClockQoS, what Gazebo
// offers); the writer is reliable so that default-QoS readers match as well.
inline TopicQos clock() {
  return {qos::state(1), qos::sensor(1)};
}

}  // namespace profile
}  // namespace amr::dds
