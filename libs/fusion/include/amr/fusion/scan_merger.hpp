#pragma once

// Scan fusion: any number of planar lidars and depth cameras merged into one 360-degree scan and
// one point list in the robot frame (docs/fusion.md, Scan fusion).
//
// What it keeps apart, because the costmap needs to know (navigation2#3753):
// - a real return (finite range within the sensor's bounds): marks, and clears up to itself;
// - "+inf": the ray saw nothing within range_max: no mark, may clear up to range_max;
// - no information: a blocked sector, NaN, -inf (closer than range_min), a range out of bounds,
//   a depth pixel without data: never marks, never clears.
// Every return is de-skewed: ray i is placed with the robot's odometry pose at its own time
// (stamp + i * time_increment, either sign), then expressed in the base frame at the output
// stamp. Plain step API: add inputs, then merge(now, tf); no clock, no DDS.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "amr/geometry/laser_scan.hpp"
#include "amr/tf/transform_buffer.hpp"

namespace amr::fusion {

/// [from, to] CCW in rad in the lidar's own frame, within [-pi, pi], from <= to (as
/// robot_model::lidarBlockedSectors gives them).
using AngularSector = std::pair<double, double>;

struct LidarConfig {
  std::string frame_id;  // scans must carry exactly this frame
  std::vector<AngularSector> blocked_sectors_rad;
};

struct ScanMergerParams {
  std::string base_frame = "base_footprint";  // output frame; z = 0 is the floor
  std::string odom_frame = "odom";            // the frame in which the robot's motion is known
  std::vector<LidarConfig> lidars;            // at least one lidar or camera
  std::vector<std::string> camera_frames;     // depth optical frames (z forward, x right, y down)

  double bin_size_rad = 0.017453292519943295;  // 1 deg (the A1's step; finer bins leave gaps)
  double output_range_min_m = 0.0;             // reported in the scan; points closer are kept
  double output_range_max_m = 12.0;            // reported; a "+inf" bin is free up to here
  double max_age_s = 0.5;                      // an input older than this (vs now) is left out
  bool deskew = true;  // false: every ray of a scan with the pose at its last ray (comparison)
  double deskew_step_s = 0.01;  // odometry looked up at this spacing, lerp between
  // When the output stamp is newer than the newest odometry, merge() waits (NotReady) this long
  // (in the caller's time), then uses the newest odometry pose and counts motion_clamped.
  double transform_wait_s = 0.1;
  // An output stamp newer than the newest odometry by at most this much is merged at once, the
  // poses past it extrapolated at the velocity of the newest 10 ms of odometry (counted:
  // motion_extrapolated); 0: wait as above.
  double max_extrapolation_s = 0.0;

  int depth_decimation = 2;          // every n-th row and column (1 = every pixel)
  double depth_min_height_m = 0.03;  // above the floor: keeps low boxes, drops the floor
  double depth_max_height_m = 1.0;   // up to the robot's height plus a margin
  double depth_range_max_m = 3.0;    // farther pixels are left out (noise grows as z^2)

  /// Readable errors; empty when valid.
  std::vector<std::string> validate() const;
};

/// Pinhole intrinsics (CameraInfo K, plumb_bob without distortion) and the image size they are
/// for. A CameraInfo that does not fit its image is dropped (camera_info_mismatch).
struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
};

/// sensor_msgs/Image 16UC1 (depth in mm, 0 = no data), row-major, no padding. A view: merge()
/// copies the points it needs at addDepth time, the pixels need not outlive the call.
struct DepthImageView {
  std::string_view frame_id;
  std::int64_t stamp_ns = 0;
  int width = 0;
  int height = 0;
  std::span<const std::uint16_t> depth_mm;
};

enum class InputStatus {
  kUsed,         // contributed to the output
  kMissing,      // nothing received yet
  kStale,        // newest input older than max_age_s
  kNoTransform,  // the sensor's mount or the robot's motion could not be looked up
};
std::string_view toString(InputStatus status);

/// Why a whole message was refused (addScan/addDepth); per-ray faults are counted instead.
enum class AddStatus {
  kAccepted,
  kWrongFrame,          // not one of the configured frames
  kEmpty,               // no rays / no pixels
  kMalformed,           // non-finite or inconsistent metadata, size mismatch
  kCameraInfoMismatch,  // intrinsics for another image size, or not a pinhole camera
  kOutOfOrder,          // older than the newest input held for that sensor
};
std::string_view toString(AddStatus status);

/// Per-input counters since construction.
struct InputCounters {
  std::uint64_t received = 0;
  std::uint64_t wrong_frame = 0;  // counted on the merger, see MergerCounters
  std::uint64_t empty = 0;
  std::uint64_t malformed = 0;
  std::uint64_t camera_info_mismatch = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t stale = 0;         // merges that left it out as too old
  std::uint64_t no_transform = 0;  // merges that left it out for lack of a transform
  // Rays (lidar) or pixels (camera) without information, by reason.
  std::uint64_t rays_nan = 0;
  std::uint64_t rays_too_close = 0;  // -inf
  std::uint64_t rays_out_of_bounds = 0;
  std::uint64_t rays_blocked = 0;
  std::uint64_t rays_free = 0;  // +inf: free up to range_max
  std::uint64_t pixels_no_data = 0;
  std::uint64_t pixels_out_of_band = 0;  // floor, ceiling, beyond depth_range_max_m
};

struct MergerCounters {
  std::uint64_t merges = 0;
  std::uint64_t not_ready = 0;            // merge() waited for odometry at the output stamp
  std::uint64_t motion_clamped = 0;       // merges that used the newest odometry after the wait
  std::uint64_t motion_extrapolated = 0;  // merges past the newest odometry, extrapolated
  std::uint64_t no_motion = 0;            // merges without de-skew: odom -> base unavailable
  std::uint64_t wrong_frame = 0;          // messages from a frame that is not configured
};

/// One point in the base frame at the output stamp, a real return.
struct Point3f {
  float x = 0.0F;
  float y = 0.0F;
  float z = 0.0F;
};

struct InputReport {
  std::string frame_id;
  InputStatus status = InputStatus::kMissing;
  double age_s = 0.0;  // of its newest data at merge time (now - last ray); inf when missing
  std::string detail;  // the lookup failure, when kNoTransform
};

struct MergeOutput {
  /// In base_frame, 360 degrees from -pi, REP-117 per bin: the nearest real return; +inf when
  /// no return but some ray said "free to its range_max" (may clear up to range_max_m); NaN
  /// when nothing at all is known (blocked, no sensor, only faults: never clear).
  geometry::LaserScanData scan;
  std::vector<Point3f> points;      // every real return, lidar and depth
  std::vector<InputReport> inputs;  // lidars in configuration order, then cameras
  bool deskewed = false;
};

enum class MergeStatus {
  kOk,
  kNoInput,   // nothing new since the last merge, or nothing usable at all
  kNotReady,  // the odometry does not reach the output stamp yet: call again later
};

class ScanMerger {
 public:
  /// Throws std::invalid_argument if params.validate() reports errors (configuration).
  explicit ScanMerger(ScanMergerParams params);

  /// Keeps the newest scan of its lidar (rays are checked and classified here).
  AddStatus addScan(const geometry::LaserScanData& scan);
  /// Keeps the newest image of its camera (back-projected here, so the pixels are not kept).
  AddStatus addDepth(const DepthImageView& image, const CameraIntrinsics& intrinsics);

  /// Merges the newest data of every input that is not older than max_age_s at `now_ns` into
  /// `out` (reused: no allocation once warm). The output stamp is the end (last ray) of the
  /// newest lidar scan, or the newest image without lidars; kNoInput when no scan arrived since
  /// the last kOk merge (one output per completed revolution).
  MergeStatus merge(std::int64_t now_ns, const tf::TransformBuffer& tf, MergeOutput& out);

  const ScanMergerParams& params() const { return params_; }
  std::size_t binCount() const { return bins_; }
  const MergerCounters& counters() const { return counters_; }
  /// Lidars in configuration order, then cameras (as MergeOutput::inputs).
  const std::vector<InputCounters>& inputCounters() const { return input_counters_; }
  std::string_view inputFrame(std::size_t input) const;

 private:
  // A lidar ray kept from addScan: its time offset and where it points in the lidar frame.
  struct Ray {
    float dt_s;  // from the scan stamp
    float x;     // the return, or the range_max end of a free ray, lidar frame
    float y;
    float half_width_m;  // of the beam at that range (range * increment / 2): bins it covers
    bool is_return;
  };
  struct LidarState {
    bool has = false;
    bool merged = false;
    std::int64_t stamp_ns = 0;
    std::int64_t first_ns = 0;  // earliest ray (the last one for a negative time_increment)
    std::int64_t end_ns = 0;    // latest ray
    double scan_time_s = 0.0;
    std::vector<Ray> rays;
  };
  struct CameraState {
    bool has = false;
    bool merged = false;
    bool counted = false;  // out-of-band pixels counted once per image
    std::int64_t stamp_ns = 0;
    std::vector<Point3f> points;  // optical frame, every back-projected pixel in range
  };
  // A transform restricted to the lidar plane (z = 0 in the lidar frame).
  struct PlaneMap {
    Eigen::Matrix<double, 3, 2> linear;
    Eigen::Vector3d offset;
  };

  int binOf(double x, double y) const;
  // Every bin the beam footprint (half width `half_width_m` at p) covers, seen from the base.
  template <typename F>
  void forBins(double x, double y, double half_width_m, F&& f) const;

  ScanMergerParams params_;
  std::size_t bins_ = 0;
  std::vector<LidarState> lidars_;
  std::vector<CameraState> cameras_;
  std::vector<InputCounters> input_counters_;
  MergerCounters counters_;
  std::vector<std::uint8_t> bin_free_;  // scratch per merge
  std::vector<float> bin_range_;
  std::vector<PlaneMap> knots_;  // scratch per lidar
  std::int64_t last_output_ns_ = 0;
};

}  // namespace amr::fusion
