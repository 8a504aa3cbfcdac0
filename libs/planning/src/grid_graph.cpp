#include "amr/planning/grid_graph.hpp"

namespace amr::planning {

std::vector<std::string> PlannerParams::validate() const {
  std::vector<std::string> problems;
  if (!std::isfinite(cost_weight) || cost_weight < 0.0 || cost_weight > 1000.0) {
    problems.push_back("cost_weight must be finite and in [0, 1000], got " +
                       std::to_string(cost_weight));
  }
  return problems;
}

GridGraph::GridGraph(const costmap::Costmap& costmap, const PlannerParams& params)
    : costmap_(&costmap), params_(params), width_(costmap.width()), height_(costmap.height()) {
  for (std::size_t c = 0; c < factor_.size(); ++c) {
    if (c < costmap::kInscribedInflatedObstacle) {
      factor_[c] = static_cast<float>(1.0 + params.cost_weight * static_cast<double>(c) / 252.0);
    } else {
      factor_[c] = kInfinity;
    }
  }
  if (params.allow_unknown) factor_[costmap::kNoInformation] = 1.0F;
}

}  // namespace amr::planning
