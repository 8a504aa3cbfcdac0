# A tour of the office map (config/maps/README.md): from the west end of the main corridor into
# N1, across to the N2 open-plan office, down the south corridor into the S4 lab and on to the
# S3 kitchen: four rooms, six door passages, two corridors. A service trolley stands in the main
# corridor between the N1 and N2 doors, 0.25 m off the north wall.
name: office_tour
description: office map, through four rooms and both corridors; a trolley in the main corridor
map: ../maps/office.yaml
seed: 5
time_limit_s: 300.0
start: {x: 1.0, y: 9.0, yaw: 0.0}
goals:
  - {x: 4.0, y: 14.0, yaw: 1.5707963267948966}   # N1 office
  - {x: 12.0, y: 14.1, yaw: 0.0}                 # N2, between the desk rows
  - {x: 17.2, y: 7.0, yaw: 0.0}                  # S4 lab, north of the shelving
  - {x: 9.0, y: 2.5, yaw: 3.141592653589793}     # S3 kitchen
goal_tolerance_m: 0.25
obstacles:
  # y 9.25 .. 9.75: leaves 1.25 m of corridor on its south side.
  - name: trolley
    shape: {type: box, size_x_m: 0.6, size_y_m: 0.5, height_m: 0.9}
    pose: {x: 7.0, y: 9.5}
