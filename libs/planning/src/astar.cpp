#include "amr/planning/astar.hpp"

#include <algorithm>
#include <limits>

namespace amr::planning {

AStar::AStar(const costmap::Costmap& costmap, const PlannerParams& params)
    : graph_(costmap, params), nodes_(graph_.vertexCount()), open_(nodes_) {}

std::size_t AStar::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + graph_.memoryBytes() + open_.memoryBytes();
}

PlanResult AStar::replan(const grid::Cell& start) {
  if (!has_goal_) return {};
  return plan(start, goal_);
}

PlanResult AStar::plan(const grid::Cell& start, const grid::Cell& goal) {
  PlanResult out;
  goal_ = goal;
  has_goal_ = true;
  out.cost = std::numeric_limits<double>::infinity();
  graph_.refresh();
  if (!graph_.inBounds(goal) || !graph_.enterable(graph_.vertex(goal))) {
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  if (!graph_.inBounds(start) ||
      graph_.costmap().cost(start.x, start.y) == costmap::kLethalObstacle) {
    out.status = PlanStatus::kInvalidStart;
    return out;
  }
  if (++search_ >= (1U << 28)) {
    for (Node& n : nodes_)
      n.tag = 0;
    search_ = 1;
  }
  const std::uint32_t open_tag = search_ << 4;
  const std::uint32_t closed_tag = open_tag | 8U;
  const CellIndex s = graph_.vertex(start);
  const CellIndex t = graph_.vertex(goal);
  const std::uint32_t gx = graph_.px(t);
  const std::uint32_t gy = graph_.py(t);
  Node* nodes = nodes_.data();

  open_.clear();
  nodes[s].g = 0.0F;
  nodes[s].tag = open_tag;
  {
    const float h = GridGraph::heuristic(graph_.px(s), graph_.py(s), gx, gy);
    open_.push(s, {h, h});
  }
  bool found = false;
  while (!open_.empty()) {
    const CellIndex u = open_.top().cell;
    open_.pop();
    nodes[u].tag |= 8U;
    ++out.expansions;
    if (u == t) {
      found = true;
      break;
    }
    const std::uint32_t ux = graph_.px(u);
    const std::uint32_t uy = graph_.py(u);
    const float gu = nodes[u].g;
    for (int d = 0; d < 8; ++d) {
      const float c = graph_.edgeCost(u, d);
      if (c == kInfinity) continue;
      const CellIndex v = graph_.neighbour(u, d);
      Node& n = nodes[v];
      const std::uint32_t state = n.tag & ~7U;
      if (state == closed_tag) continue;
      const float gv = gu + c;
      const bool queued = state == open_tag;
      if (queued && !(gv < n.g)) continue;
      n.g = gv;
      n.tag = open_tag | static_cast<std::uint32_t>(d);
      const auto vx = static_cast<std::uint32_t>(static_cast<std::int64_t>(ux) + kDirX[d]);
      const auto vy = static_cast<std::uint32_t>(static_cast<std::int64_t>(uy) + kDirY[d]);
      const float h = GridGraph::heuristic(vx, vy, gx, gy);
      if (queued) {
        open_.update(v, {gv + h, h});
      } else {
        open_.push(v, {gv + h, h});
      }
    }
  }
  if (!found) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  for (CellIndex v = t;;) {
    out.cells.push_back(graph_.cell(v));
    if (v == s) break;
    v = graph_.neighbour(v, static_cast<int>(nodes[v].tag & 7U) ^ 1);
  }
  std::reverse(out.cells.begin(), out.cells.end());
  out.cost = pathCost(graph_, out.cells);
  out.status = PlanStatus::kOk;
  return out;
}

}  // namespace amr::planning
