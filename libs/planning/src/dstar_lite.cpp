#include "amr/planning/dstar_lite.hpp"

#include <algorithm>
#include <limits>

namespace amr::planning {

namespace {
// Relative (and absolute, in cells) slack of the termination test, well above the rounding
// of float sums along paths of thousands of cells (the benchmark checks costs against A*).
constexpr float kKeySlack = 1e-4F;
}  // namespace

DStarLite::DStarLite(const costmap::Costmap& costmap, const PlannerParams& params)
    : graph_(costmap, params), g_(graph_.size(), kInfinity), rhs_(graph_.size(), kInfinity) {
  open_.resize(graph_.size());
}

std::size_t DStarLite::memoryBytes() const {
  return (g_.capacity() + rhs_.capacity()) * sizeof(float) + open_.memoryBytes() +
         pending_.capacity() * sizeof(CellIndex);
}

Key DStarLite::calculateKey(CellIndex u) const {
  const float m = std::min(g_[u], rhs_[u]);
  const std::uint32_t w = graph_.width();
  return {m + GridGraph::heuristic(start_x_, start_y_, u % w, u / w) + km_, m};
}

float DStarLite::minSuccessor(CellIndex u) const {
  const std::uint32_t w = graph_.width();
  const std::uint32_t ux = u % w;
  const std::uint32_t uy = u / w;
  float best = kInfinity;
  for (int d = 0; d < 8; ++d) {
    const float c = graph_.edgeCost(ux, uy, d);
    if (c == kInfinity) continue;
    const CellIndex s =
        u + static_cast<CellIndex>(kDirY[d] * static_cast<std::int64_t>(w) + kDirX[d]);
    best = std::min(best, c + g_[s]);
  }
  return best;
}

void DStarLite::recomputeRhs(CellIndex u) {
  if (u == goal_) return;
  rhs_[u] = hasEdgesOut(u) ? minSuccessor(u) : kInfinity;
}

void DStarLite::updateQueue(CellIndex u) {
  const bool queued = open_.contains(u);
  if (g_[u] != rhs_[u]) {
    if (queued) {
      open_.update(u, calculateKey(u));
    } else {
      open_.push(u, calculateKey(u));
    }
  } else if (queued) {
    open_.remove(u);
  }
}

std::size_t DStarLite::computeShortestPath() {
  std::size_t expansions = 0;
  const std::uint32_t w = graph_.width();
  while (!open_.empty()) {
    const IndexedHeap::Entry top = open_.top();
    // Line 10' with a slack: float sums along a path and the octile heuristic round
    // differently, so a vertex of the shortest path can key one ulp above the start and stay
    // stale. Expanding a thin band more is always allowed; it keeps the path's g exact.
    const float k_start = calculateKey(start_).k1;  // infinite while no path is known
    const float k_stop =
        k_start == kInfinity ? kInfinity : k_start * (1.0F + kKeySlack) + kKeySlack;
    if (!(top.key.k1 <= k_stop) && !(rhs_[start_] > g_[start_])) {
      break;
    }
    const CellIndex u = top.cell;
    const Key k_new = calculateKey(u);
    if (top.key < k_new) {
      open_.update(u, k_new);
      continue;
    }
    ++expansions;
    const std::uint32_t ux = u % w;
    const std::uint32_t uy = u / w;
    // Only neighbours that can enter u are predecessors; nothing can enter a blocked cell.
    const bool enterable = graph_.enterable(u);
    if (g_[u] > rhs_[u]) {
      g_[u] = rhs_[u];
      open_.pop();
      if (!enterable) continue;
      for (int d = 0; d < 8; ++d) {
        const std::int64_t sx = static_cast<std::int64_t>(ux) + kDirX[d];
        const std::int64_t sy = static_cast<std::int64_t>(uy) + kDirY[d];
        if (sx < 0 || sy < 0 || sx >= graph_.width() || sy >= graph_.height()) continue;
        const auto s = static_cast<CellIndex>(sy * w + sx);
        if (s == goal_ || !hasEdgesOut(s)) continue;
        const float c =
            graph_.edgeCost(static_cast<std::uint32_t>(sx), static_cast<std::uint32_t>(sy), d ^ 1);
        if (c == kInfinity) continue;
        rhs_[s] = std::min(rhs_[s], c + g_[u]);
        updateQueue(s);
      }
    } else {
      const float g_old = g_[u];
      g_[u] = kInfinity;
      if (enterable) {
        for (int d = 0; d < 8; ++d) {
          const std::int64_t sx = static_cast<std::int64_t>(ux) + kDirX[d];
          const std::int64_t sy = static_cast<std::int64_t>(uy) + kDirY[d];
          if (sx < 0 || sy < 0 || sx >= graph_.width() || sy >= graph_.height()) continue;
          const auto s = static_cast<CellIndex>(sy * w + sx);
          const float c = graph_.edgeCost(static_cast<std::uint32_t>(sx),
                                          static_cast<std::uint32_t>(sy), d ^ 1);
          if (c == kInfinity) continue;
          if (s != goal_ && rhs_[s] == c + g_old) recomputeRhs(s);
          updateQueue(s);
        }
      }
      recomputeRhs(u);
      updateQueue(u);
    }
  }
  return expansions;
}

PlanResult DStarLite::plan(const grid::Cell& start, const grid::Cell& goal) {
  PlanResult out;
  out.cost = std::numeric_limits<double>::infinity();
  if (!graph_.inBounds(goal) || !graph_.enterable(graph_.index(goal))) {
    goal_ = kNoCell;
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  // Initialize(): a new search rooted at the goal.
  std::fill(g_.begin(), g_.end(), kInfinity);
  std::fill(rhs_.begin(), rhs_.end(), kInfinity);
  open_.clear();
  pending_.clear();
  km_ = 0.0F;
  goal_ = graph_.index(goal);
  start_ = kNoCell;
  start_x_ = static_cast<std::uint32_t>(goal.x);
  start_y_ = static_cast<std::uint32_t>(goal.y);
  rhs_[goal_] = 0.0F;
  open_.push(goal_, calculateKey(goal_));
  return replan(start);
}

void DStarLite::updateCells(std::span<const grid::Cell> changed) {
  if (goal_ == kNoCell) return;
  for (const grid::Cell& c : changed) {
    if (graph_.inBounds(c)) pending_.push_back(graph_.index(c));
  }
}

PlanResult DStarLite::replan(const grid::Cell& start) {
  PlanResult out;
  out.cost = std::numeric_limits<double>::infinity();
  if (goal_ == kNoCell) return out;
  // A goal blocked since plan(): the changes stay pending until it is free again.
  if (!graph_.enterable(goal_)) {
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  if (!graph_.inBounds(start) ||
      graph_.costmap().cost(start.x, start.y) == costmap::kLethalObstacle) {
    out.status = PlanStatus::kInvalidStart;
    return out;
  }
  const CellIndex new_start = graph_.index(start);
  const CellIndex old_start = start_;
  const auto sx = static_cast<std::uint32_t>(start.x);
  const auto sy = static_cast<std::uint32_t>(start.y);
  // Lines 30'-31': keys already queued stay lower bounds for the new start.
  km_ += GridGraph::heuristic(start_x_, start_y_, sx, sy);
  start_x_ = sx;
  start_y_ = sy;
  start_ = new_start;
  // Lines 32'-34': a changed cell changes the edges into it and the diagonals past it, whose
  // sources are the cell and its 8 neighbours.
  const std::uint32_t w = graph_.width();
  for (const CellIndex v : pending_) {
    const std::uint32_t vx = v % w;
    const std::uint32_t vy = v / w;
    updateVertex(v);
    for (int d = 0; d < 8; ++d) {
      const std::int64_t nx = static_cast<std::int64_t>(vx) + kDirX[d];
      const std::int64_t ny = static_cast<std::int64_t>(vy) + kDirY[d];
      if (nx < 0 || ny < 0 || nx >= graph_.width() || ny >= graph_.height()) continue;
      updateVertex(static_cast<CellIndex>(ny * w + nx));
    }
  }
  pending_.clear();
  // The start's own edges out exist even if it cannot be entered; the old start's go.
  if (old_start != new_start) {
    if (old_start != kNoCell) updateVertex(old_start);
    updateVertex(new_start);
  }
  return extractPath(computeShortestPath());
}

PlanResult DStarLite::extractPath(std::size_t expansions) const {
  PlanResult out;
  out.expansions = expansions;
  out.cost = std::numeric_limits<double>::infinity();
  if (rhs_[start_] == kInfinity) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  const std::uint32_t w = graph_.width();
  CellIndex cur = start_;
  out.cells.push_back(graph_.cell(cur));
  for (std::size_t steps = 0; cur != goal_; ++steps) {
    const std::uint32_t ux = cur % w;
    const std::uint32_t uy = cur / w;
    float best = kInfinity;
    CellIndex next = kNoCell;
    for (int d = 0; d < 8; ++d) {
      const float c = graph_.edgeCost(ux, uy, d);
      if (c == kInfinity) continue;
      const CellIndex s =
          cur + static_cast<CellIndex>(kDirY[d] * static_cast<std::int64_t>(w) + kDirX[d]);
      if (c + g_[s] < best) {
        best = c + g_[s];
        next = s;
      }
    }
    if (next == kNoCell || steps > graph_.size()) {  // cannot happen with consistent g
      out.cells.clear();
      out.status = PlanStatus::kNoPath;
      return out;
    }
    cur = next;
    out.cells.push_back(graph_.cell(cur));
  }
  out.cost = pathCost(graph_, out.cells);
  out.status = PlanStatus::kOk;
  return out;
}

}  // namespace amr::planning
