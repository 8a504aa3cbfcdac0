#include "amr/planning/dstar_lite.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>

namespace amr::planning {

namespace {
// Relative (and absolute, in cells) slack of the termination test, well above the rounding
// of float sums along paths of thousands of cells: without it a vertex of the shortest path
// can key one ulp above the start and keep a stale g (the benchmark checks costs against A*).
constexpr float kKeySlack = 1e-4F;
// For the diagonals (d >= 4), the bits of the two straight directions beside them.
constexpr std::array<unsigned, 8> kDiagonalSides = {0, 0, 0, 0, 1U | 4U, 2U | 8U, 1U | 8U, 2U | 4U};
}  // namespace

DStarLite::DStarLite(const costmap::Costmap& costmap, const PlannerParams& params)
    : graph_(costmap, params), nodes_(graph_.vertexCount()), open_(graph_.vertexCount()) {}

std::size_t DStarLite::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + graph_.memoryBytes() + open_.memoryBytes() +
         first_.memoryBytes() + pending_.capacity() * sizeof(grid::Cell);
}

Key DStarLite::calculateKey(CellIndex u, std::uint32_t x, std::uint32_t y) const {
  const Node& n = nodes_[u];
  const float m = std::min(n.g, n.rhs);
  return {m + GridGraph::heuristic(start_x_, start_y_, x, y) + km_, m};
}

float DStarLite::minSuccessor(CellIndex u) const {
  float best = kInfinity;
  for (int d = 0; d < 8; ++d) {
    const float c = graph_.edgeCost(u, d);
    if (c == kInfinity) continue;
    best = std::min(best, c + nodes_[graph_.neighbour(u, d)].g);
  }
  return best;
}

void DStarLite::recomputeRhs(CellIndex u) {
  if (u == goal_) return;
  nodes_[u].rhs = hasEdgesOut(u) ? minSuccessor(u) : kInfinity;
}

void DStarLite::updateQueue(CellIndex u, std::uint32_t x, std::uint32_t y) {
  const bool queued = open_.contains(u);
  if (nodes_[u].g != nodes_[u].rhs) {
    if (queued) {
      open_.update(u, calculateKey(u, x, y));
    } else {
      open_.push(u, calculateKey(u, x, y));
    }
  } else if (queued) {
    open_.remove(u);
  }
}

std::size_t DStarLite::computeShortestPath() {
  std::size_t expansions = 0;
  Node* nodes = nodes_.data();
  const float* factors = graph_.factorData();
  const std::int64_t stride = graph_.stride();
  while (!open_.empty()) {
    const IndexedHeap::Entry top = open_.top();
    // Line 10' with the slack (see kKeySlack): expanding a thin band more is always allowed.
    // The start's key is [min(g, rhs) + k_m, ...] (h(start, start) = 0), infinite while no path
    // is known.
    const Node& ns = nodes[start_];
    const float k_start = std::min(ns.g, ns.rhs) + km_;
    const float k_stop =
        k_start == kInfinity ? kInfinity : k_start * (1.0F + kKeySlack) + kKeySlack;
    if (!(top.key.k1 <= k_stop) && !(ns.rhs > ns.g)) break;
    const CellIndex u = top.cell;
    const std::uint32_t ux = graph_.px(u);
    const std::uint32_t uy = graph_.py(u);
    const Key k_new = calculateKey(u, ux, uy);
    if (top.key < k_new) {
      open_.update(u, k_new);
      continue;
    }
    ++expansions;
    // Only neighbours that can enter u are predecessors; nothing can enter a blocked cell.
    // The edge s -> u costs step x factor(u), if its corner cells (shared by s and u) are open.
    const float factor_u = graph_.factor(u);
    Node& nu = nodes[u];
    if (nu.g > nu.rhs) {
      nu.g = nu.rhs;
      if (factor_u == kInfinity) {
        open_.pop();
        continue;
      }
      // u stays on top while its predecessors are updated; the smallest new entry replaces it
      // (mostly without a sift), the other new ones are pushed.
      std::array<IndexedHeap::Entry, 8> pushed;
      int pushed_count = 0;
      const float g_u = nu.g;
      const float* f = factors + u;
      // Bits 0-3: the straight neighbours enterable; a diagonal needs the two beside it.
      const unsigned open = static_cast<unsigned>(f[1] != kInfinity) |
                            static_cast<unsigned>(f[-1] != kInfinity) << 1U |
                            static_cast<unsigned>(f[stride] != kInfinity) << 2U |
                            static_cast<unsigned>(f[-stride] != kInfinity) << 3U;
      for (int d = 0; d < 8; ++d) {
        const std::int64_t off = graph_.offset(d);
        const CellIndex s = u + static_cast<CellIndex>(off);
        if (d >= 4 && (open & kDiagonalSides[d]) != kDiagonalSides[d]) continue;
        if (s == goal_ || (f[off] == kInfinity && s != start_)) continue;
        const float candidate = kStep[d] * factor_u + g_u;
        Node& n = nodes[s];
        if (!(candidate < n.rhs)) continue;
        n.rhs = candidate;
        if (open_.contains(s)) {
          updateQueue(s, static_cast<std::uint32_t>(static_cast<std::int64_t>(ux) + kDirX[d]),
                      static_cast<std::uint32_t>(static_cast<std::int64_t>(uy) + kDirY[d]));
        } else if (n.g != candidate) {
          pushed[pushed_count++] = {
              calculateKey(s, static_cast<std::uint32_t>(static_cast<std::int64_t>(ux) + kDirX[d]),
                           static_cast<std::uint32_t>(static_cast<std::int64_t>(uy) + kDirY[d])),
              s};
        }
      }
      const bool u_on_top = open_.top().cell == u;  // unless rounding put a successor above u
      if (pushed_count == 0) {
        if (u_on_top) {
          open_.pop();
        } else {
          open_.remove(u);
        }
        continue;
      }
      int best = 0;
      for (int i = 1; i < pushed_count; ++i) {
        if (pushed[i].key < pushed[best].key) best = i;
      }
      if (u_on_top) {
        open_.replaceTop(pushed[best].cell, pushed[best].key);
      } else {
        open_.remove(u);
        open_.push(pushed[best].cell, pushed[best].key);
      }
      for (int i = 0; i < pushed_count; ++i) {
        if (i != best) open_.push(pushed[i].cell, pushed[i].key);
      }
    } else {
      const float g_old = nu.g;
      nu.g = kInfinity;
      if (factor_u != kInfinity) {
        for (int d = 0; d < 8; ++d) {
          if (d >= 4 && !graph_.diagonalOpen(u, d)) continue;
          const CellIndex s = graph_.neighbour(u, d);
          if (s != goal_ && nodes[s].rhs == kStep[d] * factor_u + g_old) recomputeRhs(s);
          updateQueue(s, static_cast<std::uint32_t>(static_cast<std::int64_t>(ux) + kDirX[d]),
                      static_cast<std::uint32_t>(static_cast<std::int64_t>(uy) + kDirY[d]));
        }
      }
      recomputeRhs(u);
      updateQueue(u, ux, uy);
    }
  }
  return expansions;
}

PlanResult DStarLite::plan(const grid::Cell& start, const grid::Cell& goal) {
  PlanResult out;
  out.cost = std::numeric_limits<double>::infinity();
  graph_.refresh();
  pending_.clear();
  if (!graph_.inBounds(goal) || !graph_.enterable(graph_.vertex(goal))) {
    goal_ = kNoCell;
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  // Initialize(): a new search rooted at the goal.
  std::fill(nodes_.begin(), nodes_.end(), Node{});
  open_.clear();
  km_ = 0.0F;
  goal_ = graph_.vertex(goal);
  start_ = kNoCell;
  start_x_ = graph_.px(goal_);
  start_y_ = graph_.py(goal_);
  nodes_[goal_].rhs = 0.0F;
  open_.push(goal_, calculateKey(goal_, start_x_, start_y_));
  fresh_ = true;
  return replan(start);
}

std::size_t DStarLite::initialSearch() {
  std::size_t expansions = 0;
  Node* nodes = nodes_.data();
  const float* factors = graph_.factorData();
  const std::int64_t stride = graph_.stride();
  open_.clear();
  first_.clear();
  first_.push(goal_,
              GridGraph::heuristic(start_x_, start_y_, graph_.px(goal_), graph_.py(goal_)) + km_);
  while (!first_.empty()) {
    const RadixHeap::Entry top = first_.top();
    const CellIndex u = top.cell;
    Node& nu = nodes[u];
    // Queued = inconsistent (rhs < g = inf): the entries of an expanded vertex are stale.
    if (!(nu.rhs < nu.g)) {
      first_.pop();
      continue;
    }
    // The stop test of computeShortestPath; the start is never underconsistent here.
    const float k_start = std::min(nodes[start_].g, nodes[start_].rhs) + km_;
    const float k_stop =
        k_start == kInfinity ? kInfinity : k_start * (1.0F + kKeySlack) + kKeySlack;
    if (!(std::bit_cast<float>(top.key) <= k_stop)) break;
    first_.pop();
    ++expansions;
    nu.g = nu.rhs;
    const float factor_u = factors[u];
    if (factor_u == kInfinity) continue;
    const auto ux = static_cast<std::int64_t>(graph_.px(u));
    const auto uy = static_cast<std::int64_t>(graph_.py(u));
    const float* f = factors + u;
    const bool oe = f[1] != kInfinity;
    const bool ow = f[-1] != kInfinity;
    const bool on = f[stride] != kInfinity;
    const bool os = f[-stride] != kInfinity;
    const auto relax = [&](int d, float candidate) {
      const std::int64_t off = graph_.offset(d);
      const CellIndex s = u + static_cast<CellIndex>(off);
      if (s == goal_ || (f[off] == kInfinity && s != start_)) return;
      Node& n = nodes[s];
      if (!(candidate < n.rhs)) return;
      n.rhs = candidate;
      // Already queued: the new entry has the smaller key and pops first.
      first_.push(
          s, candidate +
                 GridGraph::heuristic(start_x_, start_y_, static_cast<std::uint32_t>(ux + kDirX[d]),
                                      static_cast<std::uint32_t>(uy + kDirY[d])) +
                 km_);
    };
    const float straight = factor_u + nu.g;
    const float diagonal = kSqrt2 * factor_u + nu.g;
    relax(0, straight);
    relax(1, straight);
    relax(2, straight);
    relax(3, straight);
    if (oe && on) relax(4, diagonal);
    if (ow && os) relax(5, diagonal);
    if (oe && os) relax(6, diagonal);
    if (ow && on) relax(7, diagonal);
  }
  // The vertices still queued (rhs < g = inf), once each, into the indexed heap with their
  // D* Lite keys [rhs + h + k_m, rhs].
  first_.forEach([&](const RadixHeap::Entry& e) {
    const Node& n = nodes[e.cell];
    if (n.rhs < n.g && !open_.contains(e.cell)) {
      open_.appendUnordered(e.cell, calculateKey(e.cell, graph_.px(e.cell), graph_.py(e.cell)));
    }
  });
  open_.heapify();
  first_.clear();
  return expansions;
}

void DStarLite::updateCells(std::span<const grid::Cell> changed) {
  if (goal_ == kNoCell) return;
  for (const grid::Cell& c : changed) {
    if (graph_.inBounds(c)) pending_.push_back(c);
  }
}

PlanResult DStarLite::replan(const grid::Cell& start) {
  PlanResult out;
  out.cost = std::numeric_limits<double>::infinity();
  if (goal_ == kNoCell) return out;
  // Lines 32'-34': a changed cell changes the edges into it and the diagonals past it, whose
  // sources are the cell and its 8 neighbours. Factors first, then the vertices.
  for (const grid::Cell& c : pending_)
    graph_.refreshCell(c);
  // A goal blocked since plan(): the vertices wait until it is free again.
  if (!graph_.enterable(goal_)) {
    out.status = PlanStatus::kInvalidGoal;
    return out;
  }
  if (!graph_.inBounds(start) ||
      graph_.costmap().cost(start.x, start.y) == costmap::kLethalObstacle) {
    out.status = PlanStatus::kInvalidStart;
    return out;
  }
  const CellIndex new_start = graph_.vertex(start);
  const CellIndex old_start = start_;
  // Lines 30'-31': keys already queued stay lower bounds for the new start.
  km_ += GridGraph::heuristic(start_x_, start_y_, graph_.px(new_start), graph_.py(new_start));
  start_x_ = graph_.px(new_start);
  start_y_ = graph_.py(new_start);
  start_ = new_start;
  for (const grid::Cell& c : pending_) {
    const CellIndex v = graph_.vertex(c);
    updateVertex(v);
    for (int d = 0; d < 8; ++d) {
      const CellIndex n = graph_.neighbour(v, d);
      const grid::Cell nc = graph_.cell(n);
      if (graph_.inBounds(nc)) updateVertex(n);
    }
  }
  pending_.clear();
  // The start's own edges out exist even if it cannot be entered; the old start's go.
  if (old_start != new_start) {
    if (old_start != kNoCell) updateVertex(old_start);
    updateVertex(new_start);
  }
  const std::size_t expansions = fresh_ ? initialSearch() : computeShortestPath();
  fresh_ = false;
  return extractPath(expansions);
}

PlanResult DStarLite::extractPath(std::size_t expansions) const {
  PlanResult out;
  out.expansions = expansions;
  out.cost = std::numeric_limits<double>::infinity();
  if (nodes_[start_].rhs == kInfinity) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  CellIndex cur = start_;
  out.cells.push_back(graph_.cell(cur));
  for (std::size_t steps = 0; cur != goal_; ++steps) {
    float best = kInfinity;
    CellIndex next = kNoCell;
    for (int d = 0; d < 8; ++d) {
      const float c = graph_.edgeCost(cur, d);
      if (c == kInfinity) continue;
      const CellIndex s = graph_.neighbour(cur, d);
      if (c + nodes_[s].g < best) {
        best = c + nodes_[s].g;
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
