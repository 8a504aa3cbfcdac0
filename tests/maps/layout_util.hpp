// What the map layouts (cim_lab, office) share: axis-aligned rectangles in map coordinates and
// filling them into a grid.
#pragma once

#include <cmath>
#include <cstdint>

#include "amr/maps/occupancy_grid.hpp"

namespace amr::maps::layout {

struct Rect {
  double x0, x1, y0, y1;
};

// Marks the cells whose centres lie in the rectangle; edges snap to the cell grid.
inline void fill(OccupancyGrid& g, const Rect& r, std::int8_t value) {
  const auto col = [&](double x) { return std::lround((x - g.origin.x) / g.resolution_m); };
  const auto row = [&](double y) { return std::lround((y - g.origin.y) / g.resolution_m); };
  for (long y = row(r.y0); y < row(r.y1); ++y) {
    for (long x = col(r.x0); x < col(r.x1); ++x) {
      if (g.inBounds(x, y))
        g.at(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)) = value;
    }
  }
}

}  // namespace amr::maps::layout
