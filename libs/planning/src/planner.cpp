#include "amr/planning/planner.hpp"

#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "amr/planning/astar.hpp"
#include "amr/planning/dstar_lite.hpp"

namespace amr::planning {

std::string_view toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kNoPath:
      return "no path between start and goal";
    case PlanStatus::kInvalidStart:
      return "start outside the map or in a lethal cell";
    case PlanStatus::kInvalidGoal:
      return "goal outside the map or in a cell that cannot be entered";
    case PlanStatus::kNoGoal:
      return "no goal planned yet";
  }
  return "unknown";
}

std::unique_ptr<Planner> makePlanner(Algorithm algorithm, const costmap::Costmap& costmap,
                                     const PlannerParams& params) {
  const auto problems = params.validate();
  if (!problems.empty()) throw std::invalid_argument("planner parameters: " + problems.front());
  if (algorithm == Algorithm::kAStar) return std::make_unique<AStar>(costmap, params);
  return std::make_unique<DStarLite>(costmap, params);
}

double pathCost(const GridGraph& graph, std::span<const grid::Cell> cells) {
  double cost = 0.0;
  for (std::size_t i = 1; i < cells.size(); ++i) {
    const std::int64_t dx = cells[i].x - cells[i - 1].x;
    const std::int64_t dy = cells[i].y - cells[i - 1].y;
    int dir = -1;
    for (int d = 0; d < 8; ++d) {
      if (kDirX[d] == dx && kDirY[d] == dy) dir = d;
    }
    if (dir < 0 || !graph.inBounds(cells[i - 1])) return std::numeric_limits<double>::infinity();
    const float c = graph.edgeCost(graph.vertex(cells[i - 1]), dir);
    if (c == kInfinity) return std::numeric_limits<double>::infinity();
    cost += static_cast<double>(c);
  }
  return cost;
}

}  // namespace amr::planning
