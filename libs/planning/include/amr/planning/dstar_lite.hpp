#pragma once

// D* Lite, the optimized version (Koenig and Likhachev 2002, figure 4; thesis figure 4.1):
// a backward search from the goal whose g and rhs values survive between calls, so after
// costmap changes only the affected part is repaired. k_m keeps the queue's keys lower bounds
// while the start moves. State in flat arrays: g and rhs (float), the indexed heap's handle and
// entries; no hashing.
//
// Edges leave a cell only if it can be entered, except the start (the robot may stand in an
// inscribed or unknown cell): cells that cannot be entered never join the search.

#include "amr/planning/indexed_heap.hpp"
#include "amr/planning/planner.hpp"

namespace amr::planning {

class DStarLite final : public Planner {
 public:
  DStarLite(const costmap::Costmap& costmap, const PlannerParams& params);

  std::string_view name() const override { return "dstar_lite"; }
  PlanResult plan(const grid::Cell& start, const grid::Cell& goal) override;
  void updateCells(std::span<const grid::Cell> changed) override;
  PlanResult replan(const grid::Cell& start) override;
  std::size_t memoryBytes() const override;
  const GridGraph& graph() const override { return graph_; }

 private:
  Key calculateKey(CellIndex u) const;
  bool hasEdgesOut(CellIndex u) const { return u == start_ || graph_.enterable(u); }
  float minSuccessor(CellIndex u) const;  // min over succ (c(u, s') + g(s'))
  void recomputeRhs(CellIndex u);
  void updateQueue(CellIndex u);  // the optimized UpdateVertex: queue membership and key
  void updateVertex(CellIndex u) {
    recomputeRhs(u);
    updateQueue(u);
  }
  std::size_t computeShortestPath();
  PlanResult extractPath(std::size_t expansions) const;

  GridGraph graph_;
  std::vector<float> g_;
  std::vector<float> rhs_;
  IndexedHeap open_;
  std::vector<CellIndex> pending_;  // changed cells not yet applied
  CellIndex start_ = kNoCell;
  CellIndex goal_ = kNoCell;
  std::uint32_t start_x_ = 0;
  std::uint32_t start_y_ = 0;
  float km_ = 0.0F;
};

}  // namespace amr::planning
