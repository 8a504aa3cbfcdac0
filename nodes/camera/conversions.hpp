// amr_camera: library types -> messages. Outgoing messages borrow the caller's buffers (no
// copy of the sequences), so those must outlive the publish call.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "amr/camera_io/camera_info.hpp"
#include "amr/camera_io/depth_source.hpp"
#include "amr/camera_io/iio_imu.hpp"
#include "amr/dds/sequence.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/time.hpp"

namespace amr::camera {

inline const std::string kEncoding16UC1 = "16UC1";

// Depth in millimetres as 16UC1, little-endian rows without padding (step = 2 * width).
// `bytes` receives the pixel data the message points to.
inline void toImageMsg(const camera_io::DepthFrame& frame, const std::string& frame_id,
                       std::vector<std::uint8_t>& bytes, msg::Image& out) {
  bytes.resize(2 * frame.depth.size());
  for (std::size_t i = 0; i < frame.depth.size(); ++i) {
    bytes[2 * i] = static_cast<std::uint8_t>(frame.depth[i] & 0xff);
    bytes[2 * i + 1] = static_cast<std::uint8_t>(frame.depth[i] >> 8);
  }
  out = msg::Image{};
  out.header.stamp = toTimeMsg(frame.stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  out.height = frame.height;
  out.width = frame.width;
  dds::borrow(out.encoding, kEncoding16UC1);
  out.is_bigendian = 0;
  out.step = 2 * frame.width;
  dds::borrow(out.data, bytes);
}

// `distortion` is the calibration's coefficient vector the message borrows (kept by the caller).
inline void toCameraInfoMsg(const camera_io::CameraCalibration& calibration,
                            std::vector<double>& distortion, std::int64_t stamp_ns,
                            const std::string& frame_id, msg::CameraInfo& out) {
  out = msg::CameraInfo{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  out.height = calibration.height;
  out.width = calibration.width;
  dds::borrow(out.distortion_model, calibration.distortion_model);
  dds::borrow(out.d, distortion);
  for (std::size_t i = 0; i < 9; ++i) {
    out.k[i] = calibration.k[i];
    out.r[i] = calibration.r[i];
  }
  for (std::size_t i = 0; i < 12; ++i)
    out.p[i] = calibration.p[i];
  // Binning 0/0 and an empty ROI: the calibration was already scaled to the published size.
}

struct ImuCovariances {
  std::array<double, 3> linear_acceleration{};  // diagonal variances, (m/s^2)^2
  std::array<double, 3> angular_velocity{};     // diagonal variances, (rad/s)^2
};

// No orientation estimate: orientation_covariance[0] = -1 as REP 145 asks.
inline msg::Imu toImuMsg(const camera_io::ImuSample& sample, const std::string& frame_id,
                         const ImuCovariances& covariances) {
  msg::Imu out{};
  out.header.stamp = toTimeMsg(sample.stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  out.orientation.w = 1.0;
  out.orientation_covariance[0] = -1.0;
  out.angular_velocity.x = sample.angular_velocity_radps[0];
  out.angular_velocity.y = sample.angular_velocity_radps[1];
  out.angular_velocity.z = sample.angular_velocity_radps[2];
  out.linear_acceleration.x = sample.linear_acceleration_mps2[0];
  out.linear_acceleration.y = sample.linear_acceleration_mps2[1];
  out.linear_acceleration.z = sample.linear_acceleration_mps2[2];
  for (std::size_t i = 0; i < 3; ++i) {
    out.angular_velocity_covariance[4 * i] = covariances.angular_velocity[i];
    out.linear_acceleration_covariance[4 * i] = covariances.linear_acceleration[i];
  }
  return out;
}

}  // namespace amr::camera
