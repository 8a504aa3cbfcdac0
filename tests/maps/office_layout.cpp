#include "office_layout.hpp"

#include <cmath>

namespace amr::maps::office {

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

  // Building shell: solid, then corridors, rooms and doors carved out of it.
  fill(g, {kInnerMinX - kWallM, kInnerMaxX + kWallM, kInnerMinY - kWallM, kInnerMaxY + kWallM},
       kOcc);
  fill(g, kMainCorridor, kFree);
  fill(g, kSouthCorridor, kFree);
  for (const Rect& r : kRooms)
    fill(g, r, kFree);
  for (const Rect& d : kDoors)
    fill(g, d, kFree);

  // Furniture, as a lidar map shows it: gives scan matching structure away from the walls.
  fill(g, {1.0, 2.6, 1.0, 1.8}, kOcc);  // S1 desks along the south wall
  fill(g, {3.4, 5.0, 1.0, 1.8}, kOcc);
  fill(g, {8.0, 11.0, 5.3, 6.5}, kOcc);   // S2 meeting table
  fill(g, {6.15, 12.0, 0.0, 0.6}, kOcc);  // S3 kitchen counter along the south wall
  fill(g, {16.0, 16.5, 1.0, 6.5}, kOcc);  // S4 shelving rows
  fill(g, {18.0, 18.5, 1.0, 6.5}, kOcc);
  for (const double x : {22.5, 25.5}) {  // S5 desk blocks, two rows
    fill(g, {x, x + 1.6, 1.5, 2.7}, kOcc);
    fill(g, {x, x + 1.6, 4.5, 5.7}, kOcc);
  }
  fill(g, {0.0, 0.6, 12.0, 16.0}, kOcc);      // N1 cabinets along the west wall
  for (const double x : {9.5, 12.5, 15.5}) {  // N2 desk rows
    fill(g, {x, x + 1.6, 12.0, 13.2}, kOcc);
    fill(g, {x, x + 1.6, 15.0, 16.2}, kOcc);
  }
  for (const double x : {20.0, 25.0}) {  // N3 square pillars
    fill(g, {x, x + 0.4, 13.8, 14.2}, kOcc);
  }
  // N3 machine enclosure: 0.1 m shell seen by the lidar, interior never observed.
  fill(g, {21.5, 24.0, 15.5, 17.5}, kOcc);
  fill(g, {21.6, 23.9, 15.6, 17.4}, kUnk);
  return g;
}

SaveParams saveParams() {
  SaveParams params;
  params.mode = MapMode::kTrinary;
  params.occupied_thresh = 0.65;
  // As cim_lab: below the unknown grey's occ (50/255), so unknown cells reload as unknown.
  params.free_thresh = 0.196;
  return params;
}

}  // namespace amr::maps::office
