#pragma once

// The shipped config/maps/cim_lab map, as code: the generator writes it, the tests compare the
// committed files against it. Layout described in config/maps/README.md.

#include "amr/maps/occupancy_grid.hpp"
#include "layout_util.hpp"

namespace amr::maps::cim_lab {

inline constexpr double kResolutionM = 0.05;
inline constexpr double kOriginX = -1.5;       // m, lower-left corner of the image
inline constexpr double kOriginY = -7.0;       // m
inline constexpr std::uint32_t kWidth = 620;   // 31 m
inline constexpr std::uint32_t kHeight = 300;  // 15 m

// Inner faces of the outer walls (walls are kWallM thick, outside these faces).
inline constexpr double kWallM = 0.15;
inline constexpr double kInnerMinX = 0.0;
inline constexpr double kInnerMaxX = 28.0;
inline constexpr double kInnerMinY = -6.0;
inline constexpr double kInnerMaxY = 7.0;

// Corridor along +x, centre line y = 0, free for x in [0, 28], y in [-1, 1].
inline constexpr double kCorridorHalfWidthM = 1.0;

// Axis-aligned rectangle [x0, x1) x [y0, y1) in the map frame (m).
using layout::Rect;

// Door openings in the corridor walls and between rooms (see README for names).
inline constexpr Rect kDoors[] = {
    {4.5, 5.5, 1.0, 1.15},      // N1 robotics lab
    {14.0, 15.0, 1.0, 1.15},    // N2 assembly lab
    {23.0, 24.0, 1.0, 1.15},    // N3 storage
    {3.0, 4.5, -1.15, -1.0},    // S1 workshop, wide door
    {10.0, 11.0, -1.15, -1.0},  // S1 workshop, second door
    {17.0, 18.0, -1.15, -1.0},  // S2 office
    {24.0, 25.0, -1.15, -1.0},  // S3 meeting room
    {19.0, 19.15, 5.0, 6.0},    // N2 <-> N3 internal door
};

OccupancyGrid buildGrid();

}  // namespace amr::maps::cim_lab
