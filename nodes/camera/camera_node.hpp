// amr_camera: one depth camera (the D435i's depth stream through V4L2, or recorded frames) as
// sensor_msgs/Image 16UC1 + CameraInfo, optionally decimated, and its IMU through Linux IIO as
// sensor_msgs/Imu. Devices that fail or vanish are reopened with back-off; problems are counted
// and reported on /diagnostics once per diagnostics_period_s.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/camera_io/camera_info.hpp"
#include "amr/camera_io/decimation.hpp"
#include "amr/camera_io/depth_source.hpp"
#include "amr/camera_io/iio_buffered_imu.hpp"
#include "amr/camera_io/iio_imu.hpp"
#include "amr/io/backoff.hpp"
#include "amr/params/registry.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "conversions.hpp"

namespace amr::camera {

enum class DepthSourceKind : std::uint8_t { V4l2, File };
enum class ImuMode : std::uint8_t { Sysfs, Buffered };

struct DepthParams {
  bool enabled = true;
  DepthSourceKind source = DepthSourceKind::V4l2;
  std::string device = "/dev/video0";  // V4L2 capture node offering Z16
  std::string file_path;               // source = file: directory of frames or one file
  bool file_loop = true;
  std::int32_t width = 848;  // px, capture resolution
  std::int32_t height = 480;
  double fps = 30.0;               // requested frame rate, Hz
  std::int32_t output_width = 0;   // px; 0 = publish at the capture resolution
  std::int32_t output_height = 0;  // px
  camera_io::DecimationMode decimation = camera_io::DecimationMode::MinNonZero;
  std::string camera_info_file;  // empty: config/camera/camera_<position>_depth.yaml
  std::string frame_id;          // empty: camera_<position>_depth_optical_frame
  double poll_period_s = 0.005;  // how often the node asks the source for a frame
  double stale_after_s = 1.0;    // diagnostics STALE after this long without a frame
};

struct ImuParams {
  bool enabled = true;
  ImuMode mode = ImuMode::Sysfs;  // sysfs: poll *_raw files; buffered: /dev/iio:deviceN records
  std::string sysfs_root = "/sys/bus/iio/devices";
  std::string dev_dir = "/dev";           // buffered: where the iio:deviceN nodes are
  std::int32_t buffer_length = 128;       // buffered: samples kept by the kernel per device
  std::string accel_device = "accel_3d";  // IIO `name`, or a directory such as iio:device3
  std::string gyro_device = "gyro_3d";
  double rate_hz = 100.0;  // sysfs: sample rate; buffered: how often the buffers are drained
  std::string frame_id;    // empty: camera_<position>_imu_frame
  // Output axis i = sign * sensor axis; the default takes the D435i IMU's optical-style axes
  // (x right, y down, z forward) into the URDF's camera_<position>_imu_frame (x forward, z up).
  std::vector<std::string> axes{"z", "-x", "-y"};
  std::vector<double> linear_acceleration_variance_m2ps4{0.01, 0.01, 0.01};  // diagonal
  std::vector<double> angular_velocity_variance_rad2ps2{0.01, 0.01, 0.01};   // diagonal
  double stale_after_s = 0.5;
};

struct CameraParams {
  std::string position = "front";  // front | rear: selects topics and default frame names
  DepthParams depth;
  ImuParams imu;
  double retry_initial_s = 0.5;  // first reopen delay after a device failure
  double retry_max_s = 10.0;     // longest reopen delay
  double diagnostics_period_s = 1.0;

  std::vector<std::string> validate() const;
};

// Totals of the sources already closed (a reopened device starts its counters at 0), and
// open attempts.
struct DepthTotals {
  camera_io::SourceCounters counters;
  std::uint64_t open_failures = 0;
  std::uint64_t opens = 0;
};

struct ImuTotals {
  camera_io::ImuCounters counters;
  std::uint64_t open_failures = 0;
  std::uint64_t opens = 0;
};

class CameraNode {
 public:
  using Params = CameraParams;
  static void declareParams(params::Registry& r, Params& p);

  // Throws ConfigError for a calibration that cannot be loaded or does not fit the capture
  // size, and for a file source that cannot be opened.
  CameraNode(Node& node, const Params& params);

 private:
  // Depth
  void pollDepth();
  bool openDepth(std::int64_t now_ns);
  void publishFrame(const camera_io::DepthFrame& frame);
  camera_io::SourceCounters depthCounters() const;
  // IMU
  void pollImu();
  bool openImu(std::int64_t now_ns);
  camera_io::ImuCounters imuCounters() const;

  void diagnoseDepth(DiagnosticStatusBuilder& status);
  void diagnoseImu(DiagnosticStatusBuilder& status);

  Node& node_;
  Params params_;
  std::string depth_frame_id_;
  std::string imu_frame_id_;
  std::string depth_hardware_id_;
  std::string imu_hardware_id_;
  camera_io::CameraCalibration calibration_;  // at the published size
  std::vector<double> distortion_;            // calibration_.d, borrowed by messages

  std::unique_ptr<camera_io::DepthFrameSource> depth_;
  std::optional<camera_io::Decimator> decimator_;
  io::Backoff depth_backoff_;
  std::int64_t depth_retry_at_ns_ = 0;
  std::int64_t last_frame_ns_ = 0;  // node clock, 0 = never
  bool end_of_stream_ = false;
  std::string depth_open_error_;
  DepthTotals depth_totals_;  // of sources already closed
  std::uint64_t depth_published_ = 0;
  camera_io::DepthFrame frame_;
  camera_io::DepthFrame reduced_;
  std::vector<std::uint8_t> image_bytes_;

  bool imuOpen() const { return imu_.has_value() || imu_buffered_ != nullptr; }
  void publishImu(const camera_io::ImuSample& sample);
  void imuLost(std::int64_t now_ns);

  std::optional<camera_io::IioImuReader> imu_;               // mode sysfs
  std::unique_ptr<camera_io::IioBufferedImu> imu_buffered_;  // mode buffered
  std::vector<camera_io::ImuSample> imu_batch_;
  camera_io::IioImuParams imu_params_;
  ImuCovariances imu_covariances_;
  io::Backoff imu_backoff_;
  std::int64_t imu_retry_at_ns_ = 0;
  std::int64_t last_imu_ns_ = 0;
  std::string imu_open_error_;
  ImuTotals imu_totals_;  // of readers already closed
  std::uint64_t imu_published_ = 0;

  // Last reported values, for per-period rates and "new problems" levels.
  std::uint64_t reported_frames_ = 0;
  std::uint64_t reported_rejected_ = 0;
  std::uint64_t reported_dropped_ = 0;
  std::uint64_t reported_samples_ = 0;
  std::uint64_t reported_bad_values_ = 0;

  std::shared_ptr<dds::Publisher<msg::Image>> image_pub_;
  std::shared_ptr<dds::Publisher<msg::CameraInfo>> info_pub_;
  std::shared_ptr<dds::Publisher<msg::Imu>> imu_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::camera
