#include "amr/tf_ros/message_filter.hpp"

namespace amr::tf_ros {

FrameAndTimes frameAndTimes(const msg::LaserScan& scan) {
  return {std::string(dds::view(scan.header.frame_id)),
          tf::scanTimes(tf::TimePoint{toNanoseconds(scan.header.stamp)},
                        static_cast<double>(scan.time_increment), scan.ranges._length)};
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
