#include "amr/tf_ros/conversions.hpp"

#include <array>
#include <cmath>
#include <utility>

#include "amr/dds/sequence.hpp"
#include "amr/geometry/angles.hpp"
#include "amr/runtime/time.hpp"

namespace amr::tf_ros {

PlanarCommand fromMsg(const msg::Twist& twist) {
  const std::pair<const char*, double> planar[] = {
      {"linear.x", twist.linear.x}, {"linear.y", twist.linear.y}, {"angular.z", twist.angular.z}};
  for (const auto& [name, value] : planar) {
    if (std::isfinite(value)) continue;
    const char* what = std::isnan(value) ? " is NaN" : value > 0.0 ? " is +inf" : " is -inf";
    return {std::nullopt, std::string(name) + what};
  }
  return {geometry::Twist2{twist.linear.x, twist.linear.y, twist.angular.z}, {}};
}

geometry::Transform3 fromMsg(const msg::Transform& transform) {
  geometry::Transform3 out;
  out.translation = {transform.translation.x, transform.translation.y, transform.translation.z};
  out.rotation = Eigen::Quaterniond(transform.rotation.w, transform.rotation.x,
                                    transform.rotation.y, transform.rotation.z);
  return out;
}

msg::Transform toMsg(const geometry::Transform3& transform) {
  msg::Transform out{};
  out.translation.x = transform.translation.x();
  out.translation.y = transform.translation.y();
  out.translation.z = transform.translation.z();
  out.rotation.x = transform.rotation.x();
  out.rotation.y = transform.rotation.y();
  out.rotation.z = transform.rotation.z();
  out.rotation.w = transform.rotation.w();
  return out;
}

tf::StampedTransform fromMsg(const msg::TransformStamped& transform) {
  tf::StampedTransform out;
  out.parent_frame = std::string(dds::view(transform.header.frame_id));
  out.child_frame = std::string(dds::view(transform.child_frame_id));
  out.stamp = tf::TimePoint{toNanoseconds(transform.header.stamp)};
  out.transform = fromMsg(transform.transform);
  return out;
}

void toMsg(const tf::StampedTransform& in, msg::TransformStamped& out) {
  out.header.stamp = toTimeMsg(in.stamp.count());
  dds::borrow(out.header.frame_id, in.parent_frame);
  dds::borrow(out.child_frame_id, in.child_frame);
  out.transform = toMsg(in.transform);
}

void TfMessageStorage::clear() {
  transforms_.clear();
  items_.clear();
  message_ = msg::TFMessage{};
}

const msg::TFMessage& TfMessageStorage::message() {
  items_.resize(transforms_.size());
  for (std::size_t i = 0; i < transforms_.size(); ++i)
    toMsg(transforms_[i], items_[i]);
  dds::borrow(message_.transforms, items_);
  return message_;
}

double yawFromQuaternionMsg(const msg::Quaternion& q) {
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(norm) || norm < 1e-9) return NAN;
  return geometry::yawFromQuaternion(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
}

msg::Quaternion yawToQuaternionMsg(double yaw_rad) {
  const Eigen::Quaterniond q = geometry::quaternionFromYaw(yaw_rad);
  msg::Quaternion out{};
  out.x = q.x();
  out.y = q.y();
  out.z = q.z();
  out.w = q.w();
  return out;
}

void planarCovarianceToMsg(const Eigen::Matrix3d& xyyaw, double (&out)[36]) {
  constexpr std::array<int, 3> kAxis{0, 1, 5};  // x, y, rotation about z
  for (double& v : out)
    v = 0.0;
  for (int k : {2, 3, 4})
    out[k * 6 + k] = kUnmeasuredAxisVariance;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      out[kAxis[r] * 6 + kAxis[c]] = xyyaw(r, c);
  }
}

void fromMsg(const msg::LaserScan& m, geometry::LaserScanData& out) {
  out.frame_id = std::string(dds::view(m.header.frame_id));
  out.stamp_ns = toNanoseconds(m.header.stamp);
  out.angle_min_rad = m.angle_min;
  out.angle_max_rad = m.angle_max;
  out.angle_increment_rad = m.angle_increment;
  out.time_increment_s = m.time_increment;
  out.scan_time_s = m.scan_time;
  out.range_min_m = m.range_min;
  out.range_max_m = m.range_max;
  const auto ranges = dds::view(m.ranges);
  out.ranges_m.assign(ranges.begin(), ranges.end());
  out.intensities.clear();
}

}  // namespace amr::tf_ros
