// robot_state_publisher: message <-> library types. Transforms are converted by amr_tf_ros,
// stamps by amr/runtime/time.hpp; this reads joint states.
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/msg/types.hpp"
#include "amr/robot_model/robot_model.hpp"
#include "amr/runtime/time.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/conversions.hpp"

namespace amr::robot_state_publisher {

struct JointPosition {
  std::string_view name;  // points into the message
  double position = 0.0;  // rad or m
};

struct JointStateInput {
  tf::TimePoint stamp{0};
  std::vector<JointPosition> positions;  // finite positions only
  std::size_t non_finite = 0;            // NaN/inf positions dropped
  bool malformed = false;                // name and position lengths differ: nothing used
};

// Reads the names and positions of a JointState; velocity and effort are ignored.
inline JointStateInput fromMsg(const msg::JointState& state) {
  JointStateInput out;
  out.stamp = tf::TimePoint{toNanoseconds(state.header.stamp)};
  const auto names = dds::view(state.name);
  const auto positions = dds::view(state.position);
  if (names.size() != positions.size()) {
    out.malformed = true;
    return out;
  }
  out.positions.reserve(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!std::isfinite(positions[i])) {
      ++out.non_finite;
      continue;
    }
    out.positions.push_back({dds::view(names[i]), positions[i]});
  }
  return out;
}

// A joint's parent -> child transform as a stamped transform, frame names prefixed.
inline tf::StampedTransform toStampedTransform(const std::string& parent, const std::string& child,
                                               const Eigen::Isometry3d& transform,
                                               tf::TimePoint stamp,
                                               const std::string& frame_prefix) {
  tf::StampedTransform out;
  out.parent_frame = frame_prefix + parent;
  out.child_frame = frame_prefix + child;
  out.stamp = stamp;
  out.transform = geometry::Transform3::fromIsometry(transform);
  return out;
}

}  // namespace amr::robot_state_publisher
