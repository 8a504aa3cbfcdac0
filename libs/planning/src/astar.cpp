#include "amr/planning/astar.hpp"

#include <algorithm>
#include <limits>

namespace amr::planning {

AStar::AStar(const costmap::Costmap& costmap, const PlannerParams& params)
    : graph_(costmap, params), nodes_(graph_.vertexCount()) {}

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
  // Tags of older searches are below open_tag: tag >= closed_tag is closed in this search,
  // tag >= open_tag queued or closed in it.
  const std::uint32_t open_tag = search_ << 4;
  const std::uint32_t closed_tag = open_tag | 8U;
  const CellIndex s = graph_.vertex(start);
  const CellIndex t = graph_.vertex(goal);
  const std::uint32_t gx = graph_.px(t);
  const std::uint32_t gy = graph_.py(t);
  Node* nodes = nodes_.data();
  const float* factors = graph_.factorData();
  const std::int64_t stride = graph_.stride();

  open_.clear();
  nodes[s].g = 0.0F;
  nodes[s].tag = open_tag;
  open_.push(s, GridGraph::heuristic(graph_.px(s), graph_.py(s), gx, gy));
  bool found = false;
  while (!open_.empty()) {
    const CellIndex u = open_.top().cell;
    open_.pop();
    Node& nu = nodes[u];
    if (nu.tag >= closed_tag) continue;  // a stale duplicate (g fell after it was pushed)
    nu.tag |= 8U;
    ++out.expansions;
    if (u == t) {
      found = true;
      break;
    }
    const auto ux = static_cast<std::int64_t>(graph_.px(u));
    const auto uy = static_cast<std::int64_t>(graph_.py(u));
    const float gu = nu.g;
    // The 8 moves unrolled (the border of blocked cells spares the bounds checks): the
    // straight neighbours' factors first; a diagonal needs both straight cells beside it open.
    const float* f = factors + u;
    const float fe = f[1];
    const float fw = f[-1];
    const float fn = f[stride];
    const float fs = f[-stride];
    const bool oe = fe != kInfinity;
    const bool ow = fw != kInfinity;
    const bool on = fn != kInfinity;
    const bool os = fs != kInfinity;
    const auto relax = [&](int d, float step_cost) {
      const CellIndex v = u + static_cast<CellIndex>(graph_.offset(d));
      Node& n = nodes[v];
      if (n.tag >= closed_tag) return;
      const float gv = gu + step_cost;
      if (n.tag >= open_tag && !(gv < n.g)) return;
      n.g = gv;
      n.tag = open_tag | static_cast<std::uint32_t>(d);
      // Already queued: the new entry has the smaller key and pops first; the old one is
      // skipped when it pops (the vertex is closed by then).
      open_.push(v, gv + GridGraph::heuristic(static_cast<std::uint32_t>(ux + kDirX[d]),
                                              static_cast<std::uint32_t>(uy + kDirY[d]), gx, gy));
    };
    if (oe) relax(0, fe);
    if (ow) relax(1, fw);
    if (on) relax(2, fn);
    if (os) relax(3, fs);
    if (oe && on && f[stride + 1] != kInfinity) relax(4, kSqrt2 * f[stride + 1]);
    if (ow && os && f[-stride - 1] != kInfinity) relax(5, kSqrt2 * f[-stride - 1]);
    if (oe && os && f[1 - stride] != kInfinity) relax(6, kSqrt2 * f[1 - stride]);
    if (ow && on && f[stride - 1] != kInfinity) relax(7, kSqrt2 * f[stride - 1]);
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
