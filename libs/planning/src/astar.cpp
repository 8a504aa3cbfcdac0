#include "amr/planning/astar.hpp"

#include <algorithm>
#include <limits>

namespace amr::planning {

AStar::AStar(const costmap::Costmap& costmap, const PlannerParams& params)
    : graph_(costmap, params),
      g_(graph_.size(), kInfinity),
      stamp_(graph_.size(), 0),
      parent_(graph_.size(), 0) {
  open_.resize(graph_.size());
}

std::size_t AStar::memoryBytes() const {
  return g_.capacity() * sizeof(float) + stamp_.capacity() * sizeof(std::uint32_t) +
         parent_.capacity() + open_.memoryBytes();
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
  if (!graph_.inBounds(goal) || !graph_.enterable(graph_.index(goal))) {
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  if (!graph_.inBounds(start) ||
      graph_.costmap().cost(start.x, start.y) == costmap::kLethalObstacle) {
    out.status = PlanStatus::kInvalidStart;
    return out;
  }
  if (open_stamp_ >= std::numeric_limits<std::uint32_t>::max() - 2) {
    std::fill(stamp_.begin(), stamp_.end(), 0U);
    open_stamp_ = 0;
  }
  open_stamp_ += 2;
  const std::uint32_t open = open_stamp_;
  const std::uint32_t closed = open_stamp_ + 1;
  const auto gx = static_cast<std::uint32_t>(goal.x);
  const auto gy = static_cast<std::uint32_t>(goal.y);
  const CellIndex s = graph_.index(start);
  const CellIndex t = graph_.index(goal);
  const std::uint32_t w = graph_.width();

  open_.clear();
  g_[s] = 0.0F;
  stamp_[s] = open;
  {
    const float h = GridGraph::heuristic(static_cast<std::uint32_t>(start.x),
                                         static_cast<std::uint32_t>(start.y), gx, gy);
    open_.push(s, {h, h});
  }
  bool found = false;
  while (!open_.empty()) {
    const CellIndex u = open_.top().cell;
    open_.pop();
    stamp_[u] = closed;
    ++out.expansions;
    if (u == t) {
      found = true;
      break;
    }
    const std::uint32_t ux = u % w;
    const std::uint32_t uy = u / w;
    const float gu = g_[u];
    for (int d = 0; d < 8; ++d) {
      const float c = graph_.edgeCost(ux, uy, d);
      if (c == kInfinity) continue;
      const auto vx = static_cast<std::uint32_t>(static_cast<std::int64_t>(ux) + kDirX[d]);
      const auto vy = static_cast<std::uint32_t>(static_cast<std::int64_t>(uy) + kDirY[d]);
      const CellIndex v = vy * w + vx;
      if (stamp_[v] == closed) continue;
      const float gv = gu + c;
      if (stamp_[v] == open && !(gv < g_[v])) continue;
      const bool queued = stamp_[v] == open;
      g_[v] = gv;
      stamp_[v] = open;
      parent_[v] = static_cast<std::uint8_t>(d);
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
    const grid::Cell c = graph_.cell(v);
    out.cells.push_back(c);
    if (v == s) break;
    const int d = parent_[v];
    v = static_cast<CellIndex>((c.y - kDirY[d]) * w + (c.x - kDirX[d]));
  }
  std::reverse(out.cells.begin(), out.cells.end());
  out.cost = pathCost(graph_, out.cells);
  out.status = PlanStatus::kOk;
  return out;
}

}  // namespace amr::planning
