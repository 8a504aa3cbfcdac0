// amr_obstacle_tracker: see obstacle_tracker_node.hpp and docs/perception.md (The
// amr_obstacle_tracker node).
#include "amr/runtime/run_node.hpp"
#include "obstacle_tracker_node.hpp"

int main(int argc, char** argv) {
  return amr::runNode<amr::obstacle_tracker_node::ObstacleTrackerNode>(
      argc, argv, "obstacle_tracker",
      "moving obstacles from /scan_points (background subtraction over a rolling window, blobs, "
      "Kalman tracks): tracked_obstacles in odom");
}
