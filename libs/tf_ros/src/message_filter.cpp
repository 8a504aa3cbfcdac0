#include "amr/tf_ros/message_filter.hpp"

#include <algorithm>

namespace amr::tf_ros {

FrameAndTimes frameAndTimes(const msg::LaserScan& scan) {
  return {std::string(dds::view(scan.header.frame_id)),
          tf::scanTimes(tf::TimePoint{toNanoseconds(scan.header.stamp)},
                        static_cast<double>(scan.time_increment), scan.ranges._length)};
}

tf::MessageTimes extrapolationTimes(const tf::MessageTimes& times, double max_extrapolation_s) {
  if (!(max_extrapolation_s > 0.0) || times.stamp <= tf::TimePoint{0}) return times;
  const auto shift = std::min(tf::durationFromSeconds(max_extrapolation_s),
                              times.latest - tf::TimePoint{1});  // stamps stay > 0
  const tf::TimePoint latest = times.latest - shift;
  const tf::TimePoint earliest = std::min(times.earliest, latest);
  return {std::clamp(times.stamp, earliest, latest), earliest, latest};
}

void addDiagnostics(DiagnosticStatusBuilder& status, const tf::MessageFilterCounters& counters,
                    std::string_view prefix) {
  const auto key = [prefix](std::string_view name) {
    std::string text(prefix);
    text.append(name);
    return text;
  };
  status.add(key("received"), counters.received)
      .add(key("delivered"), counters.delivered)
      .add(key("dropped"), counters.dropped())
      .add(key("dropped_queue_full"), counters.dropped_queue_full)
      .add(key("dropped_timeout"), counters.dropped_timeout)
      .add(key("dropped_unreachable"), counters.dropped_unreachable)
      .add(key("dropped_too_old"), counters.dropped_too_old)
      .add(key("dropped_invalid_stamp"), counters.dropped_invalid_stamp)
      .add(key("dropped_invalid_frame"), counters.dropped_invalid_frame)
      .add(key("dropped_out_of_order"), counters.dropped_out_of_order)
      .add(key("dropped_cleared"), counters.dropped_cleared);
}

}  // namespace amr::tf_ros
