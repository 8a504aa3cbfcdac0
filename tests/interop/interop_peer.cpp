// amr_interop_peer: a stand-in for a ROS 2 node (rclcpp over rmw_cyclonedds), written against the
// Cyclone DDS C API and the idlc-generated C types of idl/ only. It shares no code with
// libs/middleware or libs/runtime, so what it exchanges with our nodes a ROS 2 machine can too.
//
//   amr_interop_peer pub-twist [--topic /cmd_vel] [--qos default] [--rate 20] [--vx 0.15]
//                              [--vy 0.2] [--wz 0.3] [--duration S]
//   amr_interop_peer pub-scan  [--topic /scan_front] [--qos sensor|default] [--rate 10]
//                              [--duration S] [--frame lidar_front] [--rays 360] [--range 3.0]
//                              [--nearest 1.25]
//   amr_interop_peer sub TOPIC TYPE [--qos default|sensor|latched|static_listener|clock]
//                        [--count N] [--timeout S]
//
// `sub` prints one line per sample (field summary) and exits 0 once N samples arrived, 4 on
// timeout. Publishers run for --duration seconds (0: until SIGINT/SIGTERM). Bad arguments exit 2.
// The domain is ROS_DOMAIN_ID (0 if unset) on loopback: config/dds/loopback.xml, as our runtime.
#include <dds/dds.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "geometry_msgs/msg/PoseWithCovarianceStamped.h"
#include "geometry_msgs/msg/Twist.h"
#include "nav_msgs/msg/OccupancyGrid.h"
#include "nav_msgs/msg/Odometry.h"
#include "rosgraph_msgs/msg/Clock.h"
#include "sensor_msgs/msg/JointState.h"
#include "sensor_msgs/msg/LaserScan.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "amr_interop_peer: %s\n"
               "usage: amr_interop_peer pub-twist|pub-scan [--option value ...]\n"
               "       amr_interop_peer sub TOPIC TYPE [--qos P] [--count N] [--timeout S]\n",
               why.c_str());
  std::exit(2);
}

// ---- QoS: ROS 2's profiles as rmw_cyclonedds turns them into DDS QoS ----------------------------

struct Profile {
  bool reliable;
  bool transient_local;
  int32_t depth;
};

// rmw_qos_profile_default: reliable, volatile, keep last 10.
constexpr Profile kDefault{true, false, 10};
// rmw_qos_profile_sensor_data (rclcpp::SensorDataQoS): best effort, volatile, keep last 5. Also
// robot_state_publisher's /joint_states reader and Nav2's costmap /scan reader.
constexpr Profile kSensorData{false, false, 5};
// Latched: map_server's /map writer and RViz's map display reader (rclcpp::QoS(1)
// .transient_local()); tf2_ros::StaticBroadcasterQoS is the same.
constexpr Profile kLatched{true, true, 1};
// tf2_ros::StaticListenerQoS: reliable, transient local, keep last 100.
constexpr Profile kStaticListener{true, true, 100};
// rclcpp::ClockQoS (the /clock reader of every node with use_sim_time): best effort, keep last 1.
constexpr Profile kClock{false, false, 1};

Profile profileByName(const std::string& name) {
  static const std::map<std::string, Profile> profiles = {{"default", kDefault},
                                                          {"sensor", kSensorData},
                                                          {"latched", kLatched},
                                                          {"static_listener", kStaticListener},
                                                          {"clock", kClock}};
  const auto it = profiles.find(name);
  if (it == profiles.end()) usage("unknown --qos " + name);
  return it->second;
}

// Every policy rmw_cyclonedds' create_readwrite_qos() sets for a reader or writer.
dds_qos_t* makeQos(const Profile& p) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, p.depth);
  if (p.reliable) {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  } else {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  if (p.transient_local) {
    // Cyclone keeps historical data by the durability service; rmw sizes it like the history.
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, p.depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  }
  // RMW_QOS_DEADLINE_DEFAULT / RMW_QOS_LIFESPAN_DEFAULT: infinite.
  dds_qset_deadline(q, DDS_INFINITY);
  dds_qset_lifespan(q, DDS_INFINITY);
  // RMW_QOS_POLICY_LIVELINESS_SYSTEM_DEFAULT with RMW_QOS_LIVELINESS_LEASE_DURATION_DEFAULT:
  // automatic, infinite lease.
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  // rmw_cyclonedds disables autodispose, and its serializer allows XCDR1 only.
  dds_qset_writer_data_lifecycle(q, false);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

// ---- Domain, participant, topics ---------------------------------------------------------------

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// ROS 2 topic name -> DDS topic name ("/cmd_vel" -> "rt/cmd_vel").
std::string ddsTopicName(const std::string& ros_name) {
  if (ros_name.empty() || ros_name[0] != '/') usage("topic must be absolute: " + ros_name);
  return "rt" + ros_name;
}

class Participant {
 public:
  Participant() {
    const char* env = std::getenv("ROS_DOMAIN_ID");
    domain_id_ = env != nullptr ? static_cast<dds_domainid_t>(std::strtoul(env, nullptr, 10)) : 0;
    // Never Cyclone's default configuration (any interface): the loopback one of our runtime.
    const std::string config = readFile(AMR_INTEROP_DDS_CONFIG);
    if (config.empty()) fail("cannot read " AMR_INTEROP_DDS_CONFIG, 0);
    domain_ = dds_create_domain(domain_id_, config.c_str());
    if (domain_ < 0) fail("dds_create_domain", domain_);
    // rmw_cyclonedds puts the security enclave in the participant's user data.
    dds_qos_t* q = dds_create_qos();
    const char enclave[] = "enclave=/;";
    dds_qset_userdata(q, enclave, sizeof(enclave) - 1);
    participant_ = dds_create_participant(domain_id_, q, nullptr);
    dds_delete_qos(q);
    if (participant_ < 0) fail("dds_create_participant", participant_);
  }
  ~Participant() {
    dds_delete(participant_);
    dds_delete(domain_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const dds_topic_descriptor_t* withoutTypeInformation(const dds_topic_descriptor_t* d) {
    stripped_.push_back(std::make_unique<dds_topic_descriptor_t>(
        dds_topic_descriptor_t{d->m_size,
                               d->m_align,
                               d->m_flagset & ~DDS_TOPIC_XTYPES_METADATA,
                               d->m_nkeys,
                               d->m_typename,
                               d->m_keys,
                               d->m_nops,
                               d->m_ops,
                               d->m_meta,
                               {nullptr, 0},
                               {nullptr, 0},
                               d->restrict_data_representation}));
    return stripped_.back().get();
  }

  // rmw_cyclonedds registers its own serializer, which carries no XTypes type information, so
  // Cyclone matches a ROS 2 endpoint by type name alone. The peer does the same: the idlc
  // descriptor without its TypeInformation/TypeMapping.
  dds_entity_t topic(const std::string& ros_name, const dds_topic_descriptor_t* idlc_desc) {
    const dds_topic_descriptor_t* desc = withoutTypeInformation(idlc_desc);
    const std::string name = ddsTopicName(ros_name);
    const dds_entity_t t = dds_create_topic(participant_, desc, name.c_str(), nullptr, nullptr);
    if (t < 0) fail("dds_create_topic " + name, t);
    std::printf("peer: domain %u topic %s type %s\n", static_cast<unsigned>(domain_id_),
                name.c_str(), desc->m_typename);
    return t;
  }
  dds_entity_t writer(dds_entity_t topic, const Profile& p) const {
    dds_qos_t* q = makeQos(p);
    const dds_entity_t w = dds_create_writer(participant_, topic, q, nullptr);
    dds_delete_qos(q);
    if (w < 0) fail("dds_create_writer", w);
    return w;
  }
  dds_entity_t reader(dds_entity_t topic, const Profile& p) const {
    dds_qos_t* q = makeQos(p);
    const dds_entity_t r = dds_create_reader(participant_, topic, q, nullptr);
    dds_delete_qos(q);
    if (r < 0) fail("dds_create_reader", r);
    return r;
  }
  dds_entity_t handle() const { return participant_; }

  [[noreturn]] static void fail(const std::string& what, dds_return_t rc) {
    std::fprintf(stderr, "amr_interop_peer: %s failed: %s\n", what.c_str(),
                 rc < 0 ? dds_strretcode(rc) : "");
    std::exit(1);
  }

 private:
  dds_domainid_t domain_id_ = 0;
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
  std::vector<std::unique_ptr<dds_topic_descriptor_t>> stripped_;  // outlive the topics
};

// ---- Arguments ---------------------------------------------------------------------------------

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;

  std::string get(const std::string& key, const std::string& fallback) const {
    const auto it = options.find(key);
    return it == options.end() ? fallback : it->second;
  }
  double number(const std::string& key, double fallback) const {
    const auto it = options.find(key);
    if (it == options.end()) return fallback;
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0') usage("--" + key + " wants a number");
    return v;
  }
};

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.rfind("--", 0) == 0) {
      if (i + 1 >= argc) usage(s + " wants a value");
      a.options[s.substr(2)] = argv[++i];
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

int64_t wallUs() {
  return dds_time() / 1000;
}

// Sleeps until `next` (DDS clock), in short steps so a signal stops it quickly.
void sleepUntil(dds_time_t next) {
  while (g_stop == 0 && dds_time() < next) {
    dds_sleepfor(std::min<dds_duration_t>(next - dds_time(), DDS_MSECS(10)));
  }
}

// Runs `write` at `rate_hz` for `duration_s` (0: until a signal); returns the number written.
template <class WriteFn>
uint64_t publishLoop(double rate_hz, double duration_s, WriteFn write) {
  if (rate_hz <= 0.0) usage("--rate must be > 0");
  const auto period = static_cast<dds_duration_t>(1e9 / rate_hz);
  const dds_time_t start = dds_time();
  const dds_time_t end =
      duration_s > 0.0 ? start + static_cast<dds_duration_t>(duration_s * 1e9) : DDS_NEVER;
  uint64_t written = 0;
  for (dds_time_t next = start; g_stop == 0 && next < end; next += period) {
    sleepUntil(next);
    if (g_stop != 0) break;
    const dds_return_t rc = write();
    if (rc < 0) Participant::fail("dds_write", rc);
    if (written++ == 0) {
      std::printf("first_write_us=%lld\n", static_cast<long long>(wallUs()));
      std::fflush(stdout);
    }
  }
  return written;
}

// ---- pub-twist ---------------------------------------------------------------------------------

int pubTwist(const Args& a) {
  Participant pp;
  const dds_entity_t topic =
      pp.topic(a.get("topic", "/cmd_vel"), &geometry_msgs_msg_dds__Twist__desc);
  const dds_entity_t w = pp.writer(topic, profileByName(a.get("qos", "default")));
  geometry_msgs_msg_dds__Twist_ msg{};
  msg.linear.x = a.number("vx", 0.15);
  msg.linear.y = a.number("vy", 0.2);
  msg.angular.z = a.number("wz", 0.3);
  const uint64_t n = publishLoop(a.number("rate", 20.0), a.number("duration", 0.0),
                                 [&] { return dds_write(w, &msg); });
  std::printf("published %llu twists\n", static_cast<unsigned long long>(n));
  return 0;
}

// ---- pub-scan ----------------------------------------------------------------------------------

int pubScan(const Args& a) {
  Participant pp;
  const dds_entity_t topic =
      pp.topic(a.get("topic", "/scan_front"), &sensor_msgs_msg_dds__LaserScan__desc);
  const dds_entity_t w = pp.writer(topic, profileByName(a.get("qos", "sensor")));
  const auto rays = static_cast<uint32_t>(a.number("rays", 360));
  if (rays < 2) usage("--rays must be >= 2");
  std::string frame = a.get("frame", "lidar_front");
  // One ray (a quarter turn in) at --nearest, every other at --range.
  std::vector<float> ranges(rays, static_cast<float>(a.number("range", 3.0)));
  ranges[rays / 4] = static_cast<float>(a.number("nearest", 1.25));
  const double rate_hz = a.number("rate", 10.0);

  sensor_msgs_msg_dds__LaserScan_ msg{};
  msg.header.frame_id = frame.data();
  msg.angle_increment = static_cast<float>(2.0 * M_PI / rays);
  msg.angle_min = static_cast<float>(-M_PI);
  msg.angle_max = msg.angle_min + msg.angle_increment * static_cast<float>(rays - 1);
  msg.scan_time = static_cast<float>(1.0 / rate_hz);
  msg.time_increment = msg.scan_time / static_cast<float>(rays);
  msg.range_min = 0.15F;
  msg.range_max = 12.0F;
  msg.ranges._length = msg.ranges._maximum = rays;
  msg.ranges._buffer = ranges.data();
  msg.ranges._release = false;
  const uint64_t n = publishLoop(rate_hz, a.number("duration", 0.0), [&] {
    const dds_time_t now = dds_time();
    msg.header.stamp.sec = static_cast<int32_t>(now / DDS_NSECS_IN_SEC);
    msg.header.stamp.nanosec = static_cast<uint32_t>(now % DDS_NSECS_IN_SEC);
    return dds_write(w, &msg);
  });
  std::printf("published %llu scans\n", static_cast<unsigned long long>(n));
  return 0;
}

// ---- sub ---------------------------------------------------------------------------------------

const char* str(const char* s) {
  return s != nullptr ? s : "";
}
double stampS(const builtin_interfaces_msg_dds__Time_& t) {
  return t.sec + 1e-9 * t.nanosec;
}
double yawOf(const geometry_msgs_msg_dds__Quaternion_& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

void printScan(const void* p) {
  const auto& m = *static_cast<const sensor_msgs_msg_dds__LaserScan_*>(p);
  uint32_t finite = 0;
  float nearest = INFINITY;
  for (uint32_t i = 0; i < m.ranges._length; ++i) {
    const float r = m.ranges._buffer[i];
    if (!std::isfinite(r)) continue;
    ++finite;
    nearest = std::min(nearest, r);
  }
  std::printf(
      "scan frame=%s stamp=%.6f n=%u angle_min=%.6f angle_max=%.6f angle_increment=%.6f "
      "range_min=%.3f range_max=%.3f finite=%u nearest=%.3f intensities=%u\n",
      str(m.header.frame_id), stampS(m.header.stamp), m.ranges._length, m.angle_min, m.angle_max,
      m.angle_increment, m.range_min, m.range_max, finite, nearest, m.intensities._length);
}

void printOdom(const void* p) {
  const auto& m = *static_cast<const nav_msgs_msg_dds__Odometry_*>(p);
  const auto& pose = m.pose.pose;
  const auto& tw = m.twist.twist;
  std::printf("odom frame=%s child=%s stamp=%.6f x=%.4f y=%.4f yaw=%.4f vx=%.4f vy=%.4f wz=%.4f\n",
              str(m.header.frame_id), str(m.child_frame_id), stampS(m.header.stamp),
              pose.position.x, pose.position.y, yawOf(pose.orientation), tw.linear.x, tw.linear.y,
              tw.angular.z);
}

void printTf(const void* p) {
  const auto& m = *static_cast<const tf2_msgs_msg_dds__TFMessage_*>(p);
  for (uint32_t i = 0; i < m.transforms._length; ++i) {
    const auto& t = m.transforms._buffer[i];
    const auto& tr = t.transform.translation;
    const auto& q = t.transform.rotation;
    std::printf("tf frame=%s child=%s x=%.4f y=%.4f z=%.4f qx=%.4f qy=%.4f qz=%.4f qw=%.4f\n",
                str(t.header.frame_id), str(t.child_frame_id), tr.x, tr.y, tr.z, q.x, q.y, q.z,
                q.w);
  }
  std::printf("tfmessage n=%u\n", m.transforms._length);
}

void printDiagnostics(const void* p) {
  const auto& m = *static_cast<const diagnostic_msgs_msg_dds__DiagnosticArray_*>(p);
  for (uint32_t i = 0; i < m.status._length; ++i) {
    const auto& s = m.status._buffer[i];
    std::printf("diag level=%u name=\"%s\" hardware_id=\"%s\" message=\"%s\"",
                static_cast<unsigned>(s.level), str(s.name), str(s.hardware_id), str(s.message));
    for (uint32_t k = 0; k < s.values._length; ++k)
      std::printf(" %s=%s", str(s.values._buffer[k].key), str(s.values._buffer[k].value));
    std::printf("\n");
  }
}

void printClock(const void* p) {
  const auto& m = *static_cast<const rosgraph_msgs_msg_dds__Clock_*>(p);
  std::printf("clock sec=%d nanosec=%u\n", m.clock.sec, m.clock.nanosec);
}

void printJointState(const void* p) {
  const auto& m = *static_cast<const sensor_msgs_msg_dds__JointState_*>(p);
  std::printf("joints frame=%s names=", str(m.header.frame_id));
  for (uint32_t i = 0; i < m.name._length; ++i)
    std::printf("%s%s", i == 0 ? "" : ",", str(m.name._buffer[i]));
  std::printf(" position=%u velocity=%u effort=%u\n", m.position._length, m.velocity._length,
              m.effort._length);
}

void printTwist(const void* p) {
  const auto& m = *static_cast<const geometry_msgs_msg_dds__Twist_*>(p);
  std::printf("twist vx=%.4f vy=%.4f wz=%.4f\n", m.linear.x, m.linear.y, m.angular.z);
}

// Cell counts and the FNV-1a hash of the cells (row-major, bottom row first, as sent).
void printMap(const void* p) {
  const auto& m = *static_cast<const nav_msgs_msg_dds__OccupancyGrid_*>(p);
  std::uint32_t hash = 2166136261U;
  unsigned occupied = 0, free_cells = 0, unknown = 0;
  for (uint32_t i = 0; i < m.data._length; ++i) {
    const std::int8_t v = m.data._buffer[i];
    occupied += v == 100 ? 1 : 0;
    free_cells += v == 0 ? 1 : 0;
    unknown += v == -1 ? 1 : 0;
    hash = (hash ^ static_cast<std::uint8_t>(v)) * 16777619U;
  }
  std::printf(
      "map frame=%s width=%u height=%u resolution=%.4f origin_x=%.4f origin_y=%.4f cells=%u "
      "occupied=%u free=%u unknown=%u hash=%08x\n",
      str(m.header.frame_id), m.info.width, m.info.height, m.info.resolution,
      m.info.origin.position.x, m.info.origin.position.y, m.data._length, occupied, free_cells,
      unknown, hash);
}

void printPoseWithCovariance(const void* p) {
  const auto& m = *static_cast<const geometry_msgs_msg_dds__PoseWithCovarianceStamped_*>(p);
  const auto& pose = m.pose.pose;
  std::printf("pose frame=%s stamp=%.6f x=%.4f y=%.4f yaw=%.4f cov_xx=%.6f cov_yy=%.6f\n",
              str(m.header.frame_id), stampS(m.header.stamp), pose.position.x, pose.position.y,
              yawOf(pose.orientation), m.pose.covariance[0], m.pose.covariance[7]);
}

struct TypeEntry {
  const dds_topic_descriptor_t* desc;
  void (*print)(const void*);
};

const TypeEntry& typeByName(const std::string& ros_type) {
  static const std::map<std::string, TypeEntry> types = {
      {"sensor_msgs/msg/LaserScan", {&sensor_msgs_msg_dds__LaserScan__desc, printScan}},
      {"nav_msgs/msg/Odometry", {&nav_msgs_msg_dds__Odometry__desc, printOdom}},
      {"tf2_msgs/msg/TFMessage", {&tf2_msgs_msg_dds__TFMessage__desc, printTf}},
      {"diagnostic_msgs/msg/DiagnosticArray",
       {&diagnostic_msgs_msg_dds__DiagnosticArray__desc, printDiagnostics}},
      {"rosgraph_msgs/msg/Clock", {&rosgraph_msgs_msg_dds__Clock__desc, printClock}},
      {"sensor_msgs/msg/JointState", {&sensor_msgs_msg_dds__JointState__desc, printJointState}},
      {"geometry_msgs/msg/Twist", {&geometry_msgs_msg_dds__Twist__desc, printTwist}},
      {"nav_msgs/msg/OccupancyGrid", {&nav_msgs_msg_dds__OccupancyGrid__desc, printMap}},
      {"geometry_msgs/msg/PoseWithCovarianceStamped",
       {&geometry_msgs_msg_dds__PoseWithCovarianceStamped__desc, printPoseWithCovariance}},
  };
  const auto it = types.find(ros_type);
  if (it == types.end()) usage("unsupported type " + ros_type);
  return it->second;
}

int sub(const Args& a) {
  if (a.positional.size() != 2) usage("sub wants TOPIC TYPE");
  const TypeEntry& type = typeByName(a.positional[1]);
  const auto count = static_cast<uint64_t>(a.number("count", 1));
  const double timeout_s = a.number("timeout", 10.0);
  Participant pp;
  const dds_entity_t topic = pp.topic(a.positional[0], type.desc);
  const dds_entity_t r = pp.reader(topic, profileByName(a.get("qos", "default")));
  const dds_entity_t ws = dds_create_waitset(pp.handle());
  const dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, 0);
  std::printf("subscribed\n");
  std::fflush(stdout);

  const dds_time_t deadline = dds_time() + static_cast<dds_duration_t>(timeout_s * 1e9);
  uint64_t received = 0;
  while (g_stop == 0 && received < count && dds_time() < deadline) {
    dds_waitset_wait_until(ws, nullptr, 0, std::min(deadline, dds_time() + DDS_MSECS(50)));
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(r, samples, infos, 16, 16);
    if (n < 0) Participant::fail("dds_take", n);
    for (dds_return_t i = 0; i < n && received < count; ++i) {
      if (!infos[i].valid_data) continue;
      ++received;
      type.print(samples[i]);
    }
    if (n > 0) dds_return_loan(r, samples, n);
    std::fflush(stdout);
  }
  std::printf("received %llu of %llu\n", static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(count));
  return received >= count ? 0 : 4;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) usage("no mode");
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const std::string mode = argv[1];
  const Args args = parseArgs(argc, argv);
  if (mode == "pub-twist") return pubTwist(args);
  if (mode == "pub-scan") return pubScan(args);
  if (mode == "sub") return sub(args);
  usage("unknown mode " + mode);
}
