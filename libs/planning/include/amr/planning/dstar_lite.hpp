#pragma once

// D* Lite, the optimized version (Koenig and Likhachev 2002, figure 4; thesis figure 4.1):
// a backward search from the goal whose g and rhs values survive between calls, so after
// costmap changes only the affected part is repaired. k_m keeps the queue's keys lower bounds
// while the start moves. State in flat arrays: one node per vertex (g and rhs as float: 8
// bytes), the indexed heap's handle (4 bytes), the graph's factors (4 bytes), the heap's
// entries; no hashing. plan() re-reads the whole costmap; replan() applies the cells given to
// updateCells.
//
// Edges leave a cell only if it can be entered, except the start (the robot may stand in an
// inscribed or unknown cell): cells that cannot be entered never join the search.

#include "amr/planning/indexed_heap.hpp"
#include "amr/planning/planner.hpp"
#include "amr/planning/radix_heap.hpp"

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
  Key calculateKey(CellIndex u, std::uint32_t x, std::uint32_t y) const;  // (x, y) padded
  bool hasEdgesOut(CellIndex u) const { return u == start_ || graph_.enterable(u); }
  float minSuccessor(CellIndex u) const;  // min over succ (c(u, s') + g(s'))
  void recomputeRhs(CellIndex u);
  // The optimized UpdateVertex: queue membership and key.
  void updateQueue(CellIndex u, std::uint32_t x, std::uint32_t y);
  void updateVertex(CellIndex u) {
    recomputeRhs(u);
    updateQueue(u, graph_.px(u), graph_.py(u));
  }
  std::size_t computeShortestPath();
  // The first ComputeShortestPath after plan(): no vertex is underconsistent, so it is an A*
  // backward from the goal on a radix heap (first_) with keys rhs + h + k_m, which never fall
  // (a lower rhs pushes a duplicate; an expanded vertex's entries are skipped). It leaves the
  // state the general loop leaves (the same stop test; g, rhs and queue members): the
  // vertices still queued go into the indexed heap with D* Lite's keys at the end.
  std::size_t initialSearch();
  PlanResult extractPath(std::size_t expansions) const;

  struct Node {
    float g = kInfinity;
    float rhs = kInfinity;
  };

  GridGraph graph_;
  std::vector<Node> nodes_;
  IndexedHeap open_;
  RadixHeap first_;                  // the first search only (empty otherwise)
  bool fresh_ = false;               // plan() done, its first search not yet
  std::vector<grid::Cell> pending_;  // changed cells not yet applied
  CellIndex start_ = kNoCell;
  CellIndex goal_ = kNoCell;
  std::uint32_t start_x_ = 0;
  std::uint32_t start_y_ = 0;
  float km_ = 0.0F;
};

}  // namespace amr::planning
