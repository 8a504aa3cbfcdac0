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
    : costmap_(&costmap),
      params_(params),
      width_(costmap.width()),
      height_(costmap.height()),
      stride_(costmap.width() + 2) {
  for (std::size_t c = 0; c < lut_.size(); ++c) {
    if (c < costmap::kInscribedInflatedObstacle) {
      lut_[c] = static_cast<float>(1.0 + params.cost_weight * static_cast<double>(c) / 252.0);
    } else {
      lut_[c] = kInfinity;
    }
  }
  if (params.allow_unknown) lut_[costmap::kNoInformation] = 1.0F;
  for (int d = 0; d < 8; ++d) {
    offsets_[d] = kDirY[d] * static_cast<std::int64_t>(stride_) + kDirX[d];
  }
  factors_.assign(static_cast<std::size_t>(stride_) * (height_ + 2), kInfinity);
  refresh();
}

void GridGraph::refresh() {
  const std::uint8_t* cells = costmap_->data().data();
  for (std::uint32_t y = 0; y < height_; ++y) {
    const std::uint8_t* row = cells + static_cast<std::size_t>(y) * width_;
    float* out = factors_.data() + static_cast<std::size_t>(y + 1) * stride_ + 1;
    for (std::uint32_t x = 0; x < width_; ++x)
      out[x] = lut_[row[x]];
  }
}

}  // namespace amr::planning
