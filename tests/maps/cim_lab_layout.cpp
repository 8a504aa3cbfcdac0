#include "cim_lab_layout.hpp"

#include <cmath>

namespace amr::maps::cim_lab {

namespace {

using layout::fill;

constexpr std::int8_t kOcc = OccupancyGrid::kOccupied;
constexpr std::int8_t kFree = OccupancyGrid::kFree;
constexpr std::int8_t kUnk = OccupancyGrid::kUnknown;

}  // namespace

OccupancyGrid buildGrid() {
  OccupancyGrid g;
  g.resolution_m = kResolutionM;
  g.origin = Pose{kOriginX, kOriginY, 0.0};
  g.width = kWidth;
  g.height = kHeight;
  g.data.assign(static_cast<std::size_t>(kWidth) * kHeight, kUnk);

  // Building shell: solid, then rooms and corridor carved out of it.
  fill(g, {kInnerMinX - kWallM, kInnerMaxX + kWallM, kInnerMinY - kWallM, kInnerMaxY + kWallM},
       kOcc);
  const double h = kCorridorHalfWidthM;
  fill(g, {kInnerMinX, kInnerMaxX, -h, h}, kFree);  // corridor
  // North rooms (y 1.15 .. 7), partitions at x 10 and 19.
  fill(g, {0.0, 10.0, h + kWallM, kInnerMaxY}, kFree);    // N1 robotics lab
  fill(g, {10.15, 19.0, h + kWallM, kInnerMaxY}, kFree);  // N2 assembly lab
  fill(g, {19.15, 28.0, h + kWallM, kInnerMaxY}, kFree);  // N3 storage
  // South rooms (y -6 .. -1.15), partitions at x 14 and 21.
  fill(g, {0.0, 14.0, kInnerMinY, -h - kWallM}, kFree);    // S1 workshop
  fill(g, {14.15, 21.0, kInnerMinY, -h - kWallM}, kFree);  // S2 office
  fill(g, {21.15, 28.0, kInnerMinY, -h - kWallM}, kFree);  // S3 meeting room
  for (const Rect& d : kDoors)
    fill(g, d, kFree);

  // Furniture and machines, as a lidar map shows them.
  fill(g, {2.0, 4.0, 4.0, 4.8}, kOcc);      // N1 work table
  fill(g, {6.0, 8.0, 4.0, 4.8}, kOcc);      // N1 work table
  fill(g, {11.0, 18.0, 6.4, 7.0}, kOcc);    // N2 shelving along the north wall
  fill(g, {23.0, 26.0, -4.0, -3.0}, kOcc);  // S3 meeting table
  // S1 machine cell: 0.1 m shell seen by the lidar, interior never observed.
  fill(g, {6.0, 9.0, -4.5, -2.5}, kOcc);
  fill(g, {6.1, 8.9, -4.4, -2.6}, kUnk);
  return g;
}

}  // namespace amr::maps::cim_lab
