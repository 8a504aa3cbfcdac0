#pragma once

// One interface for the global planners (OMPL's lesson: one interface, one test suite). The
// problem is the graph (a costmap view and the cost model, grid_graph.hpp) plus start and goal
// cells; the solvers are D* Lite (dstar_lite.hpp) and A* (astar.hpp).
//
// Use: plan(start, goal) for a new goal; when costmap cells change, updateCells(changed) and
// then replan(robot's current cell). A* simply plans again; D* Lite repairs its last search.

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "amr/costmap/costmap.hpp"
#include "amr/grid/grid_geometry.hpp"
#include "amr/planning/grid_graph.hpp"

namespace amr::planning {

enum class PlanStatus : std::uint8_t {
  kOk,
  kNoPath,        // start and goal valid, no path between them
  kInvalidStart,  // outside the grid or in a lethal cell
  kInvalidGoal,   // outside the grid or a cell that cannot be entered
  kNoGoal,        // replan() before any plan()
};
std::string_view toString(PlanStatus status);

struct PlanResult {
  PlanStatus status = PlanStatus::kNoGoal;
  std::vector<grid::Cell> cells;  // start .. goal, 8-connected; empty unless kOk
  double cost = 0.0;              // sum of the edge costs along `cells` (cells; inf unless kOk)
  std::size_t expansions = 0;     // vertices expanded by this call
  bool ok() const { return status == PlanStatus::kOk; }
};

enum class Algorithm : std::uint8_t { kDStarLite, kAStar };

class Planner {
 public:
  Planner() = default;
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;
  virtual ~Planner() = default;

  virtual std::string_view name() const = 0;
  /// A search for a new goal (or the same goal from scratch). The start may be an inscribed or
  /// unknown cell (the robot can leave it); the goal must be enterable.
  virtual PlanResult plan(const grid::Cell& start, const grid::Cell& goal) = 0;
  /// Costmap cells whose cost changed since the last plan/replan (duplicates allowed).
  virtual void updateCells(std::span<const grid::Cell> changed) = 0;
  /// The path from the robot's current cell to the last goal, after updateCells.
  virtual PlanResult replan(const grid::Cell& start) = 0;
  /// Bytes of search state held (excluding the costmap).
  virtual std::size_t memoryBytes() const = 0;
  virtual const GridGraph& graph() const = 0;

  double bytesPerCell() const {
    const std::size_t n = graph().size();
    return n == 0 ? 0.0 : static_cast<double>(memoryBytes()) / static_cast<double>(n);
  }
};

/// The planner of `algorithm` on `costmap` (kept by reference; its size is fixed).
/// Throws std::invalid_argument when params.validate() reports problems.
std::unique_ptr<Planner> makePlanner(Algorithm algorithm, const costmap::Costmap& costmap,
                                     const PlannerParams& params);

/// Sum of the edge costs along a cell path, infinity if a step is not an edge of the graph.
double pathCost(const GridGraph& graph, std::span<const grid::Cell> cells);

}  // namespace amr::planning
