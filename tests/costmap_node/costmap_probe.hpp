// What the costmap tests see of the graph: the costmaps and their updates (global and local),
// the node's /diagnostics; and what they inject: /map, /scan_points, /tf_static. Costmaps are
// kept as the last full grid with every update applied on top, as RViz's map display does.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amr/dds/sequence.hpp"
#include "amr/runtime/node.hpp"
#include "amr/runtime/time.hpp"
#include "amr/runtime/topics.hpp"
#include "diagnostics.hpp"
#include "process.hpp"
#include "spin.hpp"

namespace amr::test::costmap {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using Status = amr::test::DiagnosticCopy;

struct Update {
  std::string frame;
  std::int64_t stamp_ns = 0;
  std::int32_t x = 0, y = 0;
  std::uint32_t width = 0, height = 0;
  std::vector<std::int8_t> data;
  bool covers(std::int64_t cx, std::int64_t cy) const {
    return cx >= x && cy >= y && cx < x + static_cast<std::int64_t>(width) &&
           cy < y + static_cast<std::int64_t>(height);
  }
  std::int8_t at(std::int64_t cx, std::int64_t cy) const {
    return data[static_cast<std::size_t>((cy - y) * width + (cx - x))];
  }
};

// One costmap as a subscriber sees it.
struct Grid {
  std::size_t fulls = 0;
  std::string frame;
  std::uint32_t width = 0, height = 0;
  double resolution = 0.0, origin_x = 0.0, origin_y = 0.0;
  std::vector<std::int8_t> data;
  std::vector<Update> updates;  // every update received, in order

  // Cell of a point of the costmap frame (no bounds check).
  std::int64_t cellX(double x_m) const {
    return static_cast<std::int64_t>(std::floor((x_m - origin_x) / resolution));
  }
  std::int64_t cellY(double y_m) const {
    return static_cast<std::int64_t>(std::floor((y_m - origin_y) / resolution));
  }
  std::int8_t at(std::int64_t cx, std::int64_t cy) const {
    return data[static_cast<std::size_t>(cy * width + cx)];
  }
  void full(const msg::OccupancyGrid& m) {
    ++fulls;
    frame = std::string(dds::view(m.header.frame_id));
    width = m.info.width;
    height = m.info.height;
    resolution = m.info.resolution;
    origin_x = m.info.origin.position.x;
    origin_y = m.info.origin.position.y;
    const auto d = dds::view(m.data);
    data.assign(d.begin(), d.end());
  }
  void update(const msg::OccupancyGridUpdate& m) {
    Update u;
    u.frame = std::string(dds::view(m.header.frame_id));
    u.stamp_ns = toNanoseconds(m.header.stamp);
    u.x = m.x;
    u.y = m.y;
    u.width = m.width;
    u.height = m.height;
    const auto d = dds::view(m.data);
    u.data.assign(d.begin(), d.end());
    if (u.data.size() == static_cast<std::size_t>(u.width) * u.height && u.x >= 0 && u.y >= 0 &&
        u.x + u.width <= width && u.y + u.height <= height) {
      for (std::uint32_t j = 0; j < u.height; ++j)
        for (std::uint32_t i = 0; i < u.width; ++i)
          data[static_cast<std::size_t>(u.y + j) * width + u.x + i] = u.data[j * u.width + i];
    }
    updates.push_back(std::move(u));
  }
};

class Probe {
 public:
  // `node_name` selects the /diagnostics statuses kept ("<node_name>: <task>").
  explicit Probe(std::string node_name = "global_costmap") : node_name_(std::move(node_name)) {
    NodeOptions o;
    o.name = unique("costmap_probe");
    o.domain_id = useOwnDomain();
    o.log_level = "warn";
    node = std::make_unique<Node>(o);
    global_sub_ = node->createSubscription(
        topics::kGlobalCostmap,
        [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) { global.full(m); });
    global_updates_sub_ = node->createSubscription(
        topics::kGlobalCostmapUpdates,
        [this](const msg::OccupancyGridUpdate& m, const dds::SampleInfo&) { global.update(m); });
    local_sub_ = node->createSubscription(
        topics::kLocalCostmap,
        [this](const msg::OccupancyGrid& m, const dds::SampleInfo&) { local.full(m); });
    diag_sub_ = node->createSubscription(
        topics::kDiagnostics, [this](const msg::DiagnosticArray& a, const dds::SampleInfo&) {
          forEachStatus(a, node_name_ + ": ", [this](const std::string& task, Status s) {
            statuses[task] = std::move(s);
          });
        });
  }

  bool spinUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout,
                 const std::function<void()>& each = {}) {
    return amr::test::spinUntil(*node, done, timeout, each);
  }

  const Status* status(const std::string& name) const {
    const auto it = statuses.find(name);
    return it == statuses.end() ? nullptr : &it->second;
  }
  long long counter(const std::string& status_name, const std::string& key) const {
    const Status* s = status(status_name);
    return s == nullptr ? -1 : s->counter(key);
  }

  std::unique_ptr<Node> node;
  Grid global;
  Grid local;
  std::map<std::string, Status> statuses;  // by task: "output /global_costmap/costmap", ...

 private:
  std::string node_name_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> global_sub_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGridUpdate>> global_updates_sub_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> local_sub_;
  std::shared_ptr<dds::Subscription<msg::DiagnosticArray>> diag_sub_;
};

// x, y, z float32 points as scan fusion publishes /scan_points; `fields` 2 leaves out z.
struct CloudMessage {
  std::vector<std::string> names{"x", "y", "z"};
  std::vector<msg::PointField> fields;
  std::vector<std::uint8_t> bytes;
  std::string frame;
  msg::PointCloud2 cloud{};

  void set(const std::vector<std::array<float, 3>>& points, std::int64_t stamp_ns,
           std::string frame_id, std::size_t field_count = 3) {
    frame = std::move(frame_id);
    bytes.resize(points.size() * 12);
    if (!points.empty()) std::memcpy(bytes.data(), points.data(), bytes.size());
    fields.assign(field_count, msg::PointField{});
    for (std::size_t i = 0; i < field_count; ++i) {
      dds::borrow(fields[i].name, names[i]);
      fields[i].offset = static_cast<std::uint32_t>(4 * i);
      fields[i].datatype = msg::PointFieldConstants::FLOAT32;
      fields[i].count = 1;
    }
    cloud = msg::PointCloud2{};
    cloud.header.stamp = toTimeMsg(stamp_ns);
    dds::borrow(cloud.header.frame_id, frame);
    cloud.height = 1;
    cloud.width = static_cast<std::uint32_t>(points.size());
    dds::borrow(cloud.fields, fields.data(), fields.size());
    cloud.point_step = 12;
    cloud.row_step = static_cast<std::uint32_t>(bytes.size());
    dds::borrow(cloud.data, bytes);
    cloud.is_dense = true;
  }
};

}  // namespace amr::test::costmap
