#pragma once

// The shipped config/maps/office map, as code: the generator writes it, the tests compare the
// committed files against it. Layout described in config/maps/README.md.

#include "amr/maps/map_io.hpp"
#include "amr/maps/occupancy_grid.hpp"
#include "layout_util.hpp"

namespace amr::maps::office {

inline constexpr double kResolutionM = 0.05;
inline constexpr double kOriginX = -1.0;       // m, lower-left corner of the image
inline constexpr double kOriginY = -1.0;       // m
inline constexpr std::uint32_t kWidth = 600;   // 30 m
inline constexpr std::uint32_t kHeight = 400;  // 20 m

// Inner faces of the outer walls (walls are kWallM thick, outside these faces).
inline constexpr double kWallM = 0.15;
inline constexpr double kInnerMinX = 0.0;
inline constexpr double kInnerMaxX = 28.0;
inline constexpr double kInnerMinY = 0.0;
inline constexpr double kInnerMaxY = 18.0;

// Axis-aligned rectangle [x0, x1) x [y0, y1) in the map frame (m).
using layout::Rect;

// Corridors: the main one along +x (centre line y = 9) and a spur south from it (centre x = 14).
inline constexpr Rect kMainCorridor = {0.0, 28.0, 8.0, 10.0};
inline constexpr Rect kSouthCorridor = {13.0, 15.0, 0.0, 8.0};

// Free room interiors (names in the README).
inline constexpr Rect kRooms[] = {
    {0.0, 6.0, 0.0, 7.85},       // S1 office
    {6.15, 12.85, 4.0, 7.85},    // S2 meeting room
    {6.15, 12.85, 0.0, 3.85},    // S3 kitchen
    {15.15, 21.0, 0.0, 7.85},    // S4 lab
    {21.15, 28.0, 0.0, 7.85},    // S5 open office
    {0.0, 8.0, 10.15, 18.0},     // N1 office
    {8.15, 18.0, 10.15, 18.0},   // N2 open-plan office
    {18.15, 28.0, 10.15, 18.0},  // N3 workshop
};

// Door openings through the 0.15 m walls, all at least 0.9 m wide (the robot is 0.58 m wide).
inline constexpr Rect kDoors[] = {
    {2.5, 3.5, 7.85, 8.0},      // S1 -> main corridor
    {9.0, 10.0, 7.85, 8.0},     // S2 -> main corridor
    {12.85, 13.0, 1.5, 2.5},    // S3 -> south corridor
    {15.0, 15.15, 5.0, 6.0},    // S4 -> south corridor
    {19.0, 20.0, 7.85, 8.0},    // S4 -> main corridor
    {24.0, 25.0, 7.85, 8.0},    // S5 -> main corridor
    {21.0, 21.15, 2.0, 3.0},    // S4 <-> S5
    {6.0, 6.15, 1.0, 1.9},      // S1 <-> S3, the narrow one (0.9 m)
    {3.5, 4.5, 10.0, 10.15},    // N1 -> main corridor
    {10.0, 11.0, 10.0, 10.15},  // N2 -> main corridor, west
    {15.5, 16.5, 10.0, 10.15},  // N2 -> main corridor, east
    {23.0, 24.0, 10.0, 10.15},  // N3 -> main corridor
    {18.0, 18.15, 16.6, 17.6},  // N2 <-> N3
};

OccupancyGrid buildGrid();
// How the generator saves it: trinary, thresholds 0.65 / 0.196 as cim_lab.
SaveParams saveParams();

}  // namespace amr::maps::office
