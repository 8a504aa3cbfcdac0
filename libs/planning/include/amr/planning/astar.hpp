#pragma once

// A* on the shared graph and cost model: the baseline and the cross-check of D* Lite. Flat
// arrays (g, parent direction, a search stamp that replaces clearing them), the indexed heap
// with keys [g + h, h] (ties go to the deeper vertex). updateCells has nothing to keep:
// replan() is a new search to the last goal.

#include "amr/planning/indexed_heap.hpp"
#include "amr/planning/planner.hpp"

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
  GridGraph graph_;
  std::vector<float> g_;
  std::vector<std::uint32_t> stamp_;  // == open_stamp_: g valid; == open_stamp_ + 1: closed
  std::vector<std::uint8_t> parent_;  // direction from the parent
  IndexedHeap open_;
  std::uint32_t open_stamp_ = 0;
  bool has_goal_ = false;
  grid::Cell goal_;
};

}  // namespace amr::planning
