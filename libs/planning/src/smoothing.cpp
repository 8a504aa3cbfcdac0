#include "amr/planning/smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace amr::planning {

namespace {

std::uint8_t effectiveCost(const costmap::Costmap& costmap, std::int64_t x, std::int64_t y) {
  const std::uint8_t c = costmap.cost(x, y);
  return c == costmap::kNoInformation ? 0 : c;
}

bool cellOk(const GridGraph& graph, std::int64_t x, std::int64_t y, std::uint8_t max_cost) {
  if (x < 0 || y < 0 || x >= graph.width() || y >= graph.height()) return false;
  const std::uint8_t cost = graph.costmap().cost(x, y);
  if (!graph.enterableCost(cost)) return false;
  return (cost == costmap::kNoInformation ? 0 : cost) <= max_cost;
}

}  // namespace

bool lineOfSight(const GridGraph& graph, const grid::Cell& a, const grid::Cell& b,
                 std::uint8_t max_cost) {
  // Supercover walk between centres in integer arithmetic: compare where the segment crosses
  // the next vertical and horizontal cell edges, (0.5 + ix) / nx against (0.5 + iy) / ny.
  const std::int64_t nx = std::abs(b.x - a.x);
  const std::int64_t ny = std::abs(b.y - a.y);
  const std::int64_t step_x = b.x > a.x ? 1 : -1;
  const std::int64_t step_y = b.y > a.y ? 1 : -1;
  std::int64_t x = a.x;
  std::int64_t y = a.y;
  if (!cellOk(graph, x, y, max_cost)) return false;
  for (std::int64_t ix = 0, iy = 0; ix < nx || iy < ny;) {
    const std::int64_t decision = (1 + 2 * ix) * ny - (1 + 2 * iy) * nx;
    if (decision == 0) {  // through a corner: both side cells count
      if (!cellOk(graph, x + step_x, y, max_cost) || !cellOk(graph, x, y + step_y, max_cost)) {
        return false;
      }
      x += step_x;
      y += step_y;
      ++ix;
      ++iy;
    } else if (decision < 0) {
      x += step_x;
      ++ix;
    } else {
      y += step_y;
      ++iy;
    }
    if (!cellOk(graph, x, y, max_cost)) return false;
  }
  return true;
}

std::vector<grid::Cell> shortcutPath(const GridGraph& graph, std::span<const grid::Cell> cells) {
  std::vector<grid::Cell> anchors;
  if (cells.empty()) return anchors;
  const costmap::Costmap& costmap = graph.costmap();
  std::size_t i = 0;
  anchors.push_back(cells[0]);
  while (i + 1 < cells.size()) {
    // Extend the segment from anchor i while the line of sight holds.
    std::uint8_t replaced_max = effectiveCost(costmap, cells[i].x, cells[i].y);
    std::size_t j = i + 1;
    replaced_max = std::max(replaced_max, effectiveCost(costmap, cells[j].x, cells[j].y));
    while (j + 1 < cells.size()) {
      const std::uint8_t next_max =
          std::max(replaced_max, effectiveCost(costmap, cells[j + 1].x, cells[j + 1].y));
      if (!lineOfSight(graph, cells[i], cells[j + 1], next_max)) break;
      replaced_max = next_max;
      ++j;
    }
    anchors.push_back(cells[j]);
    i = j;
  }
  return anchors;
}

std::vector<PathPose> samplePath(const costmap::Costmap& costmap,
                                 std::span<const grid::Cell> anchors) {
  std::vector<PathPose> poses;
  if (anchors.empty()) return poses;
  const double res = costmap.resolution();
  double yaw = 0.0;
  double offset = 0.0;  // distance into the current segment of the next sample
  for (std::size_t k = 0; k + 1 < anchors.size(); ++k) {
    const Eigen::Vector2d a = costmap.cellCentre(anchors[k].x, anchors[k].y);
    const Eigen::Vector2d b = costmap.cellCentre(anchors[k + 1].x, anchors[k + 1].y);
    const Eigen::Vector2d ab = b - a;
    const double length = ab.norm();
    if (length == 0.0) continue;
    yaw = std::atan2(ab.y(), ab.x());
    double t = offset;
    for (; t < length - 1e-9; t += res) {
      const Eigen::Vector2d p = a + ab * (t / length);
      poses.push_back({p.x(), p.y(), yaw});
    }
    offset = t - length;
  }
  const Eigen::Vector2d last = costmap.cellCentre(anchors.back().x, anchors.back().y);
  poses.push_back({last.x(), last.y(), yaw});
  return poses;
}

std::vector<PathPose> smoothPath(const GridGraph& graph, std::span<const grid::Cell> cells) {
  const std::vector<grid::Cell> anchors = shortcutPath(graph, cells);
  return samplePath(graph.costmap(), anchors);
}

double pathLength(std::span<const PathPose> path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    length += std::hypot(path[i].x_m - path[i - 1].x_m, path[i].y_m - path[i - 1].y_m);
  return length;
}

}  // namespace amr::planning
