// amr_camera as a process over DDS: recorded frames and an IIO directory fixture in, Image,
// CameraInfo, Imu and /diagnostics out; start-up errors exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "amr/camera_io/camera_info.hpp"
#include "amr/camera_io/file_depth_source.hpp"
#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "diagnostics.hpp"
#include "fixture.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace {

using namespace std::chrono_literals;
using amr::camera_io::test::TempDir;
using amr::camera_io::test::writeBytes;
using amr::camera_io::test::writeText;
using amr::test::ChildProcess;

constexpr std::uint32_t kWidth = 64;
constexpr std::uint32_t kHeight = 48;
constexpr double kAccelScale = 0.0023956;  // m/s^2 per LSB
constexpr double kGyroScale = 0.0010653;   // rad/s per LSB

std::string cameraBin() {
  return amr::test::binDir() + "/amr_camera";
}

// Frame k: distinct values with both bytes varying, some holes (0).
std::vector<std::uint16_t> fixtureFrame(int k) {
  std::vector<std::uint16_t> p(static_cast<std::size_t>(kWidth) * kHeight);
  for (std::size_t i = 0; i < p.size(); ++i)
    p[i] = (i % 11 == 0) ? 0 : static_cast<std::uint16_t>(300 + 1000 * k + 97 * (i % 500));
  return p;
}

std::vector<std::uint8_t> littleEndian(const std::vector<std::uint16_t>& p) {
  std::vector<std::uint8_t> b;
  for (std::uint16_t v : p) {
    b.push_back(static_cast<std::uint8_t>(v & 0xff));
    b.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  return b;
}

amr::camera_io::CameraCalibration fixtureCalibration() {
  amr::camera_io::CameraCalibration c;
  c.width = kWidth;
  c.height = kHeight;
  c.camera_name = "test_depth";
  c.k = {40.5, 0, 31.25, 0, 41.0, 23.5, 0, 0, 1};
  c.d = {0.01, -0.02, 0.0, 0.0, 0.003};
  c.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.p = {40.5, 0, 31.25, 0, 0, 41.0, 23.5, 0, 0, 0, 1, 0};
  return c;
}

// Frames, calibration and an IIO tree with two HID-style devices.
struct Fixture {
  TempDir dir;
  explicit Fixture(const std::string& tag) : dir(tag) {
    std::filesystem::create_directories(dir / "frames");
    for (int k = 0; k < 3; ++k) {
      writeBytes(dir / ("frames/f" + std::to_string(k) + ".pgm"),
                 amr::camera_io::encodePgm16(kWidth, kHeight, fixtureFrame(k)));
    }
    amr::camera_io::writeCameraInfo(dir / "depth.yaml", fixtureCalibration());
    writeText(dir / "iio/iio:device0/name", "gyro_3d\n");
    writeText(dir / "iio/iio:device0/in_anglvel_x_raw", "100\n");
    writeText(dir / "iio/iio:device0/in_anglvel_y_raw", "-200\n");
    writeText(dir / "iio/iio:device0/in_anglvel_z_raw", "300\n");
    writeText(dir / "iio/iio:device0/in_anglvel_scale", "0.0010653\n");
    writeText(dir / "iio/iio:device1/name", "accel_3d\n");
    writeText(dir / "iio/iio:device1/in_accel_x_raw", "-12\n");
    writeText(dir / "iio/iio:device1/in_accel_y_raw", "40\n");
    writeText(dir / "iio/iio:device1/in_accel_z_raw", "4096\n");
    writeText(dir / "iio/iio:device1/in_accel_scale", "0.0023956\n");
  }

  std::vector<std::string> args(const std::string& name) const {
    return {"--name",  name,
            "--param", "depth.source:=file",
            "--param", "depth.file_path:=" + (dir / "frames").string(),
            "--param", "depth.width:=64",
            "--param", "depth.height:=48",
            "--param", "depth.fps:=20.0",
            "--param", "depth.camera_info_file:=" + (dir / "depth.yaml").string(),
            "--param", "imu.sysfs_root:=" + (dir / "iio").string(),
            "--param", "imu.rate_hz:=50.0",
            "--param", "imu.axes:=[x, y, z]",
            "--param", "imu.linear_acceleration_variance_m2ps4:=[0.1, 0.2, 0.3]",
            "--param", "imu.angular_velocity_variance_rad2ps2:=[0.01, 0.02, 0.03]",
            "--param", "diagnostics_period_s:=0.2",
            "--param", "retry_initial_s:=0.05"};
  }
};

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct ImageCopy {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::string encoding;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t step = 0;
  std::uint8_t is_bigendian = 1;
  std::vector<std::uint8_t> data;
};

struct InfoCopy {
  std::int64_t stamp_ns = 0;
  std::string frame_id;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::string distortion_model;
  std::vector<double> d;
  std::array<double, 9> k{};
  std::array<double, 9> r{};
  std::array<double, 12> p{};
};

using StatusCopy = amr::test::DiagnosticCopy;

// Subscribes to everything amr_camera publishes and keeps copies.
class Listener {
 public:
  explicit Listener(const std::string& name) {
    amr::NodeOptions o;
    o.name = amr::test::unique(name);
    o.domain_id = amr::test::useOwnDomain();
    o.log_level = "warn";
    node_ = std::make_unique<amr::Node>(o);
    image_sub_ = node_->createSubscription(
        amr::topics::kDepthFront, [this](const amr::msg::Image& m, const amr::dds::SampleInfo&) {
          ImageCopy c;
          c.stamp_ns = amr::toNanoseconds(m.header.stamp);
          c.frame_id = amr::dds::view(m.header.frame_id);
          c.encoding = amr::dds::view(m.encoding);
          c.width = m.width;
          c.height = m.height;
          c.step = m.step;
          c.is_bigendian = m.is_bigendian;
          const auto d = amr::dds::view(m.data);
          c.data.assign(d.begin(), d.end());
          images.push_back(std::move(c));
        });
    info_sub_ = node_->createSubscription(
        amr::topics::kDepthFrontInfo,
        [this](const amr::msg::CameraInfo& m, const amr::dds::SampleInfo&) {
          InfoCopy c;
          c.stamp_ns = amr::toNanoseconds(m.header.stamp);
          c.frame_id = amr::dds::view(m.header.frame_id);
          c.width = m.width;
          c.height = m.height;
          c.distortion_model = amr::dds::view(m.distortion_model);
          const auto d = amr::dds::view(m.d);
          c.d.assign(d.begin(), d.end());
          std::copy(std::begin(m.k), std::end(m.k), c.k.begin());
          std::copy(std::begin(m.r), std::end(m.r), c.r.begin());
          std::copy(std::begin(m.p), std::end(m.p), c.p.begin());
          infos.push_back(std::move(c));
        });
    imu_sub_ = node_->createSubscription(
        amr::topics::kImu, [this](const amr::msg::Imu& m, const amr::dds::SampleInfo&) {
          imus.push_back(m);
          imus.back().header.frame_id = nullptr;  // points into the sample: keep a copy
          imu_frames.emplace_back(amr::dds::view(m.header.frame_id));
        });
    diag_sub_ = node_->createSubscription(
        amr::topics::kDiagnostics,
        [this](const amr::msg::DiagnosticArray& m, const amr::dds::SampleInfo&) {
          amr::test::forEachStatus(m, "", [this](const std::string&, StatusCopy c) {
            statuses.push_back(std::move(c));
          });
        });
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    return amr::test::spinUntil(*node_, done, timeout, {}, std::chrono::milliseconds(20));
  }

  // The latest status whose name ends with `suffix`, if any.
  const StatusCopy* lastStatus(const std::string& suffix) const {
    for (auto it = statuses.rbegin(); it != statuses.rend(); ++it) {
      if (it->name.size() >= suffix.size() &&
          it->name.compare(it->name.size() - suffix.size(), suffix.size(), suffix) == 0)
        return &*it;
    }
    return nullptr;
  }

  std::vector<ImageCopy> images;
  std::vector<InfoCopy> infos;
  std::vector<amr::msg::Imu> imus;
  std::vector<std::string> imu_frames;
  std::vector<StatusCopy> statuses;

 private:
  std::unique_ptr<amr::Node> node_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Image>> image_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::CameraInfo>> info_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::Imu>> imu_sub_;
  std::shared_ptr<amr::dds::Subscription<amr::msg::DiagnosticArray>> diag_sub_;
};

int frameIndexOf(const ImageCopy& image) {
  for (int k = 0; k < 3; ++k)
    if (image.data == littleEndian(fixtureFrame(k))) return k;
  return -1;
}

TEST(CameraNode, RecordedFramesAndIioFixtureComeOutAsImageCameraInfoAndImu) {
  Fixture fx("node_main");
  Listener listener("camera_listener");
  ChildProcess camera(cameraBin(), fx.args(amr::test::unique("camera")));
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        return listener.images.size() >= 7 && listener.infos.size() >= 7 &&
               listener.imus.size() >= 5;
      },
      30s))
      << camera.output();

  // Images: the fixture frames, byte for byte (best effort: a sample may be lost, so the
  // order is not checked, but every frame must show up).
  std::set<int> seen;
  for (const ImageCopy& img : listener.images) {
    EXPECT_EQ(img.encoding, "16UC1");
    EXPECT_EQ(img.width, kWidth);
    EXPECT_EQ(img.height, kHeight);
    EXPECT_EQ(img.step, 2 * kWidth);
    EXPECT_EQ(img.is_bigendian, 0);
    EXPECT_EQ(img.frame_id, "camera_front_depth_optical_frame");
    const int k = frameIndexOf(img);
    ASSERT_GE(k, 0) << "image bytes match no fixture frame";
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 3u);
  // Stamps 1/20 s apart (the playback schedule, not arrival times).
  for (std::size_t i = 1; i < listener.images.size(); ++i) {
    EXPECT_GE(listener.images[i].stamp_ns - listener.images[i - 1].stamp_ns, 50'000'000 - 1);
  }

  // Every image has a CameraInfo with the same stamp and the calibration's values.
  const auto cal = fixtureCalibration();
  for (const ImageCopy& img : listener.images) {
    const auto info = std::find_if(listener.infos.begin(), listener.infos.end(),
                                   [&](const InfoCopy& c) { return c.stamp_ns == img.stamp_ns; });
    ASSERT_NE(info, listener.infos.end()) << "no camera_info for stamp " << img.stamp_ns;
    EXPECT_EQ(info->frame_id, img.frame_id);
    EXPECT_EQ(info->width, kWidth);
    EXPECT_EQ(info->height, kHeight);
    EXPECT_EQ(info->distortion_model, "plumb_bob");
    EXPECT_EQ(info->d, cal.d);
    EXPECT_EQ(info->k, cal.k);
    EXPECT_EQ(info->r, cal.r);
    EXPECT_EQ(info->p, cal.p);
  }

  // Imu: raw * scale in SI units, the configured covariances, no orientation.
  for (const auto& frame : listener.imu_frames)
    EXPECT_EQ(frame, "camera_front_imu_frame");
  for (const auto& m : listener.imus) {
    EXPECT_DOUBLE_EQ(m.linear_acceleration.x, -12 * kAccelScale);
    EXPECT_DOUBLE_EQ(m.linear_acceleration.y, 40 * kAccelScale);
    EXPECT_DOUBLE_EQ(m.linear_acceleration.z, 4096 * kAccelScale);
    EXPECT_DOUBLE_EQ(m.angular_velocity.x, 100 * kGyroScale);
    EXPECT_DOUBLE_EQ(m.angular_velocity.y, -200 * kGyroScale);
    EXPECT_DOUBLE_EQ(m.angular_velocity.z, 300 * kGyroScale);
    EXPECT_EQ(m.orientation_covariance[0], -1.0);
    const double la[9] = {0.1, 0, 0, 0, 0.2, 0, 0, 0, 0.3};
    const double av[9] = {0.01, 0, 0, 0, 0.02, 0, 0, 0, 0.03};
    for (int i = 0; i < 9; ++i) {
      EXPECT_EQ(m.linear_acceleration_covariance[i], la[i]);
      EXPECT_EQ(m.angular_velocity_covariance[i], av[i]);
    }
  }

  // Diagnostics say OK for both.
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        const auto* d = listener.lastStatus("depth");
        const auto* i = listener.lastStatus("imu");
        return d && i && d->level == 0 && i->level == 0;
      },
      10s))
      << camera.output();
  camera.signal(SIGTERM);
  EXPECT_EQ(camera.wait(10s), 0) << camera.output();
}

TEST(CameraNode, DecimatedImageAndScaledIntrinsics) {
  Fixture fx("node_decim");
  Listener listener("camera_decim_listener");
  ChildProcess camera(
      cameraBin(),
      fx.args(amr::test::unique("camera")) +
          std::vector<std::string>{"--param", "depth.output_width:=16", "--param",
                                   "depth.output_height:=12", "--param", "depth.decimation:=median",
                                   "--param", "imu.enabled:=false"});
  ASSERT_TRUE(listener.spinUntil(
      [&] { return listener.images.size() >= 3 && listener.infos.size() >= 3; }, 30s))
      << camera.output();
  // 64x48 -> 16x12: 4x4 blocks; lower median of the non-zero values.
  std::vector<std::vector<std::uint8_t>> expected;
  for (int k = 0; k < 3; ++k) {
    const auto full = fixtureFrame(k);
    std::vector<std::uint16_t> small;
    for (std::uint32_t j = 0; j < 12; ++j) {
      for (std::uint32_t i = 0; i < 16; ++i) {
        std::vector<std::uint16_t> block;
        for (std::uint32_t y = 4 * j; y < 4 * j + 4; ++y)
          for (std::uint32_t x = 4 * i; x < 4 * i + 4; ++x)
            if (full[y * kWidth + x] != 0) block.push_back(full[y * kWidth + x]);
        std::sort(block.begin(), block.end());
        small.push_back(block.empty() ? 0 : block[(block.size() - 1) / 2]);
      }
    }
    expected.push_back(littleEndian(small));
  }
  for (const ImageCopy& img : listener.images) {
    EXPECT_EQ(img.width, 16u);
    EXPECT_EQ(img.height, 12u);
    EXPECT_EQ(img.step, 32u);
    EXPECT_NE(std::find(expected.begin(), expected.end(), img.data), expected.end());
  }
  const auto cal = fixtureCalibration();
  const InfoCopy& info = listener.infos.front();
  EXPECT_EQ(info.width, 16u);
  EXPECT_EQ(info.height, 12u);
  EXPECT_DOUBLE_EQ(info.k[0], cal.k[0] / 4.0);
  EXPECT_DOUBLE_EQ(info.k[4], cal.k[4] / 4.0);
  EXPECT_DOUBLE_EQ(info.k[2], (cal.k[2] + 0.5) / 4.0 - 0.5);
  EXPECT_DOUBLE_EQ(info.k[5], (cal.k[5] + 0.5) / 4.0 - 0.5);
  EXPECT_DOUBLE_EQ(info.p[0], cal.p[0] / 4.0);
  EXPECT_DOUBLE_EQ(info.p[2], (cal.p[2] + 0.5) / 4.0 - 0.5);
  EXPECT_EQ(info.d, cal.d);
  camera.signal(SIGTERM);
  EXPECT_EQ(camera.wait(10s), 0) << camera.output();
}

TEST(CameraNode, GarbageSysfsValueIsCountedAndReportedThenRecovers) {
  Fixture fx("node_garbage");
  Listener listener("camera_garbage_listener");
  ChildProcess camera(cameraBin(), fx.args(amr::test::unique("camera")) +
                                       std::vector<std::string>{"--param", "depth.enabled:=false"});
  ASSERT_TRUE(listener.spinUntil([&] { return !listener.imus.empty(); }, 30s)) << camera.output();
  writeText(fx.dir / "iio/iio:device1/in_accel_y_raw", "4x0\n");
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        const auto* s = listener.lastStatus("imu");
        return s && s->level == amr::msg::DiagnosticStatusConstants::WARN;
      },
      10s))
      << camera.output();
  const StatusCopy warn = *listener.lastStatus("imu");
  EXPECT_NE(warn.message.find("in_accel_y_raw: not a number: '4x0'"), std::string::npos)
      << warn.message;
  EXPECT_GT(std::stoull(warn.values.at("bad_values")), 0u);
  EXPECT_EQ(camera.wait(0ms), std::nullopt) << "the node must keep running";

  writeText(fx.dir / "iio/iio:device1/in_accel_y_raw", "41\n");
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        return !listener.imus.empty() &&
               listener.imus.back().linear_acceleration.y == 41 * kAccelScale;
      },
      10s))
      << camera.output();
  camera.signal(SIGTERM);
  EXPECT_EQ(camera.wait(10s), 0) << camera.output();
}

TEST(CameraNode, BadRecordedFramesAreCountedAndASlowStreamIsStale) {
  Fixture fx("node_bad_frames");
  // A frame of the wrong size between the good ones.
  writeBytes(fx.dir / "frames/f1.pgm", amr::camera_io::encodePgm16(32, 48, fixtureFrame(1)));
  Listener listener("camera_bad_listener");
  ChildProcess camera(
      cameraBin(),
      fx.args(amr::test::unique("camera")) +
          std::vector<std::string>{"--param", "imu.enabled:=false", "--param",
                                   "depth.stale_after_s:=0.1", "--param", "depth.fps:=4.0"});
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        const auto* s = listener.lastStatus("depth");
        return s && s->level == amr::msg::DiagnosticStatusConstants::WARN;
      },
      30s))
      << camera.output();
  const StatusCopy warn = *listener.lastStatus("depth");
  EXPECT_EQ(warn.values.at("rejected"), "1");
  EXPECT_NE(warn.message.find("32x48, expected 64x48"), std::string::npos) << warn.message;
  // 4 Hz frames and a 0.1 s staleness limit: most reports in between say STALE.
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        const auto* s = listener.lastStatus("depth");
        return s && s->level == amr::msg::DiagnosticStatusConstants::STALE;
      },
      10s))
      << camera.output();
  for (const ImageCopy& img : listener.images)
    EXPECT_NE(frameIndexOf(img), 1) << "the bad frame was published";
  EXPECT_EQ(camera.wait(0ms), std::nullopt) << "the node must keep running";
  camera.signal(SIGTERM);
  EXPECT_EQ(camera.wait(10s), 0) << camera.output();
}

TEST(CameraNode, V4l2PathThatIsNotADeviceIsReportedAndRetried) {
  Fixture fx("node_v4l2");
  writeText(fx.dir / "video0", "not a camera");
  Listener listener("camera_v4l2_listener");
  ChildProcess camera(cameraBin(),
                      {"--name", amr::test::unique("camera"), "--param",
                       "depth.device:=" + (fx.dir / "video0").string(), "--param",
                       "depth.camera_info_file:=config/camera/camera_front_depth.yaml", "--param",
                       "imu.enabled:=false", "--param", "diagnostics_period_s:=0.2", "--param",
                       "retry_initial_s:=0.05", "--param", "retry_max_s:=0.2"});
  ASSERT_TRUE(listener.spinUntil(
      [&] {
        const auto* s = listener.lastStatus("depth");
        return s && std::stoull(s->values.at("open_failures")) >= 3;
      },
      30s))
      << camera.output();
  const StatusCopy s = *listener.lastStatus("depth");
  EXPECT_EQ(s.level, amr::msg::DiagnosticStatusConstants::ERROR);
  EXPECT_NE(s.message.find("not a character device"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find((fx.dir / "video0").string()), std::string::npos) << s.message;
  EXPECT_TRUE(listener.images.empty());
  camera.signal(SIGTERM);
  EXPECT_EQ(camera.wait(10s), 0) << camera.output();
}

TEST(CameraNode, BufferedIioRecordsBecomeImuMessagesWithKernelTimestamps) {
  TempDir root("node_buffered");
  amr::camera_io::test::writeBufferedDevice(root, "iio:device4", "accel_3d", "accel", "0.01");
  amr::camera_io::test::writeBufferedDevice(root, "iio:device5", "gyro_3d", "anglvel", "0.001");
  // Realtime (the IIO default clock) stamps around now, 5 ms apart.
  const std::int64_t t0 = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
  Listener listener("camera_buffered_listener");
  ChildProcess camera(cameraBin(), {"--name", amr::test::unique("camera"), "--param",
                                    "depth.enabled:=false", "--param", "imu.mode:=buffered",
                                    "--param", "imu.sysfs_root:=" + (root / "sys").string(),
                                    "--param", "imu.dev_dir:=" + (root / "dev").string(), "--param",
                                    "imu.axes:=[x, y, z]", "--param", "diagnostics_period_s:=0.2"});
  // Records are written once the node is seen, so none is published before the match.
  ASSERT_TRUE(listener.spinUntil([&] { return listener.lastStatus("imu") != nullptr; }, 30s))
      << camera.output();
  amr::camera_io::test::appendRecord(root / "dev/iio:device4", 0, 0, 981, t0);
  for (int k = 0; k < 4; ++k) {
    amr::camera_io::test::appendRecord(root / "dev/iio:device5", static_cast<std::int16_t>(k), -5,
                                       7, t0 + 5'000'000 * (k + 1));
  }
  ASSERT_TRUE(listener.spinUntil([&] { return listener.imus.size() >= 4; }, 30s))
      << camera.output();
  ASSERT_EQ(listener.imus.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const auto& m = listener.imus[static_cast<std::size_t>(k)];
    EXPECT_DOUBLE_EQ(m.angular_velocity.x, 0.001 * k);
    EXPECT_DOUBLE_EQ(m.angular_velocity.y, -0.005);
    EXPECT_DOUBLE_EQ(m.angular_velocity.z, 0.007);
    EXPECT_DOUBLE_EQ(m.linear_acceleration.z, 9.81);
    // The record's timestamp, moved from the realtime clock to the node's (the same clock here).
    EXPECT_NEAR(static_cast<double>(amr::toNanoseconds(m.header.stamp)),
                static_cast<double>(t0 + 5'000'000 * (k + 1)), 1e6);
  }
  EXPECT_EQ(listener.imu_frames.front(), "camera_front_imu_frame");
  camera.signal(SIGTERM);
  EXPECT_EQ(camera.wait(10s), 0) << camera.output();
  std::ifstream enable(root / "sys/iio:device5/buffer/enable");
  std::string state;
  std::getline(enable, state);
  EXPECT_EQ(state, "0") << "buffers are disabled again on shutdown";
}

TEST(CameraNode, StartupErrorsExitWithCode2AndNameTheProblem) {
  Fixture fx("node_errors");
  amr::test::useOwnDomain();
  std::string text = amr::camera_io::toCameraInfoYaml(fixtureCalibration());
  text.erase(text.find("distortion_model:"), std::string("distortion_model: plumb_bob\n").size());
  writeText(fx.dir / "no_model.yaml", text);
  struct Case {
    std::vector<std::string> extra;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"--param", "depth.camera_info_file:=" + (fx.dir / "no_model.yaml").string()},
       "distortion_model: missing"},
      {{"--param", "depth.width:=80"},
       "calibration is 64x48 but depth.width x depth.height is "
       "80x48"},
      {{"--param", "depth.file_path:=" + (fx.dir / "nowhere").string()}, "depth.file_path"},
      {{"--param", "imu.axes:=[x, x, z]"}, "imu.axes must name x, y and z once each"},
      {{"--param", "depth.output_width:=16"}, "must both be 0 or both set"},
      {{"--param", "depth.decimation:=mean"}, "expected one of {min_nonzero, median}"},
  };
  for (const Case& c : cases) {
    const auto r = amr::test::runCommand(cameraBin(), fx.args("camera_err") + c.extra, 30s);
    EXPECT_EQ(r.code, 2) << c.expected << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.expected << "\n" << r.output;
  }
}

}  // namespace
