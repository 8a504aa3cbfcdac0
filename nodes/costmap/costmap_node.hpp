// amr_costmap: one executable, run as two instances from parameters (docs/perception.md, The
// amr_costmap node).
//  - global (instance global, frame map): static layer from /map, obstacle layer from
//    /scan_points, inflation from the robot's footprint; publishes /global_costmap/costmap
//    (latched; whenever the geometry changes) and /global_costmap/costmap_updates (the box of
//    the cells that changed, map_msgs/OccupancyGridUpdate).
//  - local (instance local, frame odom): a rolling window centred on the robot, aligned with the
//    odom axes, updated with every cloud; publishes /local_costmap/costmap. local_costmap/clear
//    (the navigator's clear_costmap recovery) makes the obstacle layer forget its marks.
// Each cloud waits in a tf MessageFilter until the costmap frame and the robot's base frame are
// known at its stamp; its rays start at the origin of the cloud's frame (scan fusion's
// base_footprint). Bad input (malformed clouds, NaN points, a map in another frame or invalid,
// unknown frames) is refused, counted and named on /diagnostics; the node keeps running.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/static_layer.hpp"
#include "amr/msg/types.hpp"
#include "amr/runtime/diagnostics.hpp"
#include "amr/runtime/node.hpp"
#include "amr/tf/transform_buffer.hpp"
#include "amr/tf_ros/cloud_intake.hpp"
#include "amr/tf_ros/footprint_params.hpp"
#include "amr/tf_ros/transform_listener.hpp"
#include "conversions.hpp"

namespace amr::costmap_node {

enum class Instance { kGlobal, kLocal };

class CostmapNode {
 public:
  struct Params {
    Instance instance = Instance::kGlobal;  // topics global_costmap/* or local_costmap/*
    std::string global_frame = "map";       // the costmap's frame
    std::string robot_base_frame = "base_footprint";
    costmap::LayeredCostmapParams costmap;  // resolution, size, origin, rolling_window
    bool static_enabled = true;
    std::string map_topic = "map";
    costmap::StaticLayerParams static_layer;
    bool obstacle_enabled = true;
    std::string points_topic = "scan_points";
    // The fused scan whose "+inf" bins (nothing within range_max) clear: /scan_points holds
    // returns only, so without it an object that left open space would stay marked. Paired with
    // the cloud of the same stamp (scan fusion publishes both); empty: off.
    std::string free_space_scan_topic = "scan";
    costmap::ObstacleLayerParams obstacle_layer;
    bool inflation_enabled = true;
    costmap::InflationLayerParams inflation_layer;
    tf_ros::FootprintSource footprint_source;  // a polygon, or the URDF's collision shapes
    bool always_send_full_costmap = false;
    // With updates published since the last whole costmap, the whole costmap again this often:
    // the latched costmap is then at most this old for a subscriber that joins late (the
    // planner after a restart), which the last updates alone cannot bring up to date. 0: only
    // when the geometry changes (Nav2's behaviour).
    double full_costmap_period_s = 5.0;
    std::int32_t filter_queue_size = 10;
    double filter_timeout_s = 0.3;
    double diagnostics_period_s = kDefaultDiagnosticsPeriodS;

    std::vector<std::string> validate() const;
  };

  static void declareParams(params::Registry& r, Params& p);
  CostmapNode(Node& node, const Params& p);

 private:
  using Problem = InputProblem;  // amr/runtime/diagnostics.hpp

  void onCloud(const tf_ros::CloudInFrame& in);
  void onScan(const msg::LaserScan& m);
  void addFreeRays(const tf_ros::CloudInFrame& in);
  void onMap(const msg::OccupancyGrid& m);
  void onClear(const msg::ClearCostmap& m);
  void runUpdate(std::int64_t stamp_ns, double robot_x_m, double robot_y_m);
  void publishFull(std::int64_t stamp_ns);
  void publishUpdate(std::int64_t stamp_ns, const costmap::CellBox& box);
  void republishFull();
  bool recent(const Problem& p) const;
  void reportMap(DiagnosticStatusBuilder& s);
  void reportObservations(DiagnosticStatusBuilder& s);
  void reportCostmap(DiagnosticStatusBuilder& s);

  Node& node_;
  Params p_;
  tf::TransformBuffer buffer_;
  tf_ros::TransformListener listener_;
  costmap::LayeredCostmap costmap_;
  std::shared_ptr<costmap::StaticLayer> static_layer_;
  std::shared_ptr<costmap::ObstacleLayer> obstacle_layer_;
  std::shared_ptr<costmap::InflationLayer> inflation_layer_;
  costmap::Observation observation_;  // reused
  costmap::Observation free_space_;   // reused
  maps::OccupancyGrid grid_;          // the last full costmap published
  costmap::OccupancyGridUpdate update_;
  msg::OccupancyGrid grid_msg_{};
  msg::OccupancyGridUpdate update_msg_{};
  MapInput map_in_;

  // Inputs.
  std::uint64_t maps_received_ = 0;
  std::uint64_t maps_accepted_ = 0;
  Problem map_rejected_;  // invalid, rotated or in another frame
  std::uint64_t clouds_used_ = 0;
  std::uint64_t waiting_for_map_ = 0;  // clouds before the first map (static layer on)
  // The last scans of free_space_scan_topic, waiting for the cloud of their stamp.
  std::vector<geometry::LaserScanData> scans_;
  std::size_t next_scan_ = 0;
  std::uint64_t scans_received_ = 0;
  std::uint64_t clouds_with_scan_ = 0;     // the scan of the cloud's stamp cleared its free bins
  std::uint64_t clouds_without_scan_ = 0;  // no scan of that stamp (yet): returns alone
  Problem scan_frame_mismatch_;            // a scan in another frame than the clouds
  std::uint64_t clears_ = 0;               // local_costmap/clear requests applied

  // Outputs.
  std::optional<std::pair<double, double>> robot_xy_;  // last robot position in global_frame
  std::uint64_t full_published_ = 0;
  std::uint64_t updates_published_ = 0;
  std::uint64_t unchanged_cycles_ = 0;
  std::uint64_t full_republished_ = 0;  // by full_costmap_period_s
  bool updates_since_full_ = false;
  costmap::CellBox last_box_;
  std::int64_t last_stamp_ns_ = 0;  // of the last cycle

  std::unique_ptr<tf_ros::CloudIntake> clouds_;  // when the obstacle layer is on
  std::shared_ptr<dds::Subscription<msg::LaserScan>> scan_sub_;
  std::shared_ptr<dds::Subscription<msg::OccupancyGrid>> map_sub_;
  std::shared_ptr<dds::Subscription<msg::ClearCostmap>> clear_sub_;  // local, obstacle layer on
  std::shared_ptr<dds::Publisher<msg::OccupancyGrid>> costmap_pub_;
  std::shared_ptr<dds::Publisher<msg::OccupancyGridUpdate>> updates_pub_;
  DiagnosticsUpdater diagnostics_;
};

}  // namespace amr::costmap_node
