#pragma once

// A* on the shared graph and cost model: the baseline and the cross-check of D* Lite. One flat
// array of nodes (g and a tag: search number, closed bit, parent direction; the search number
// replaces clearing the array) and a radix heap on f = g + h (f never falls: the heuristic is
// consistent), O(1) amortized per operation; a lower g pushes a duplicate, a closed vertex's
// entries are skipped when they pop. Equal f pop last in, first out (the deepest first). Every
// plan() re-reads the costmap (a search from scratch), so updateCells has nothing to do;
// replan() is a new search to the last goal.

#include "amr/planning/planner.hpp"
#include "amr/planning/radix_heap.hpp"

namespace amr::planning {

class AStar final : public Planner {
 public:
  AStar(const costmap::Costmap& costmap, const PlannerParams& params);

  std::string_view name() const override { return "astar"; }
  PlanResult plan(const grid::Cell& start, const grid::Cell& goal) override;
  void updateCells(std::span<const grid::Cell> /*changed*/) override {}
  PlanResult replan(const grid::Cell& start) override;
  std::size_t memoryBytes() const override;
  const GridGraph& graph() const override { return graph_; }

 private:
  struct Node {
    float g = kInfinity;
    std::uint32_t tag = 0;  // search << 4 | closed << 3 | direction from the parent
  };

  GridGraph graph_;
  std::vector<Node> nodes_;
  RadixHeap open_;
  std::uint32_t search_ = 0;
  bool has_goal_ = false;
  grid::Cell goal_;
};

}  // namespace amr::planning
