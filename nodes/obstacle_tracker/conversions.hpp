// obstacle_tracker: messages <-> amr_perception types, in one place. Outgoing messages BORROW the
// buffers they are made from (amr::dds::borrow), so those must outlive the publish call.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/msg/types.hpp"
#include "amr/perception/obstacle_tracker.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf_ros/point_cloud.hpp"

namespace amr::obstacle_tracker_node {

// /scan_points: the one PointCloud2 parser (amr/tf_ros/point_cloud.hpp).
using tf_ros::Cloud;
using tf_ros::CloudStatus;
using tf_ros::fromMsg;
using tf_ros::toString;

/// One track as amr_msgs/TrackedObstacle: the centre (z 0, identity orientation: a disc has no
/// heading), the velocity, the radius, the filter's 4 x 4 covariance of [x, y, vx, vy] row-major,
/// the age and the moving flag. Ids are the tracker's (from 1; uint32 on the wire).
inline void toMsg(const perception::Track& t, msg::TrackedObstacle& out) {
  out = msg::TrackedObstacle{};
  out.id = static_cast<std::uint32_t>(t.id);
  out.pose.position.x = t.position_m.x();
  out.pose.position.y = t.position_m.y();
  out.pose.orientation.w = 1.0;
  out.velocity.x = t.velocity_mps.x();
  out.velocity.y = t.velocity_mps.y();
  out.radius = t.radius_m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      out.covariance[4 * r + c] = t.covariance(r, c);
  out.age = t.age_s;
  out.moving = t.moving;
}

/// amr_msgs/TrackedObstacleArray of `tracks` at `stamp_ns` in `frame_id`; the message borrows
/// `buffer` (filled here) and `frame_id`.
inline void toMsg(const std::vector<perception::Track>& tracks, std::int64_t stamp_ns,
                  const std::string& frame_id, std::vector<msg::TrackedObstacle>& buffer,
                  msg::TrackedObstacleArray& out) {
  buffer.clear();
  msg::TrackedObstacle o{};
  for (const auto& t : tracks) {
    toMsg(t, o);
    buffer.push_back(o);
  }
  out = msg::TrackedObstacleArray{};
  out.header.stamp = toTimeMsg(stamp_ns);
  dds::borrow(out.header.frame_id, frame_id);
  dds::borrow(out.obstacles, buffer);
}

}  // namespace amr::obstacle_tracker_node
