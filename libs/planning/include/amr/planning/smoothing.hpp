#pragma once

// The drivable path from a cell path: line-of-sight shortcutting, then samples every costmap
// resolution with the yaw along the path (docs/planning.md, Smoothing).
//
// Shortcutting keeps a subsequence of the cells (anchors; first and last always). A straight
// segment between two cell centres replaces the cells between them only if every cell of its
// supercover (every cell the segment touches, both side cells where it passes exactly through
// a corner) can be entered and none costs more than the costliest cell it replaces, so the
// smoothed path never enters a lethal or inscribed cell nor drifts closer to obstacles.

#include <cstdint>
#include <span>
#include <vector>

#include "amr/grid/grid_geometry.hpp"
#include "amr/planning/grid_graph.hpp"

namespace amr::planning {

struct PathPose {
  double x_m = 0.0;  // costmap frame
  double y_m = 0.0;
  double yaw_rad = 0.0;  // direction of travel
};

/// Length of the polyline through the poses, m (0 for fewer than two).
double pathLength(std::span<const PathPose> path);

/// Whether the segment between the centres of a and b (both in the grid) touches only
/// enterable cells with effective cost <= max_cost (unknown counts as 0 when enterable).
bool lineOfSight(const GridGraph& graph, const grid::Cell& a, const grid::Cell& b,
                 std::uint8_t max_cost);

/// The anchors of the shortcut path (see above); `cells` is an 8-connected path.
std::vector<grid::Cell> shortcutPath(const GridGraph& graph, std::span<const grid::Cell> cells);

/// The polyline through the anchors' centres, sampled every `resolution` (the last sample is
/// the last centre), each pose facing along its segment.
std::vector<PathPose> samplePath(const costmap::Costmap& costmap,
                                 std::span<const grid::Cell> anchors);

/// shortcutPath, then samplePath.
std::vector<PathPose> smoothPath(const GridGraph& graph, std::span<const grid::Cell> cells);

}  // namespace amr::planning
