# Issue 16's system test of a goal that cannot be reached: a wall of boxes across the cim_lab
# corridor 1.5 m east of the start, west of every door (the first, S1's, starts at x 3), so no
# room leads around it (config/maps/README.md). The goal at the east end must end FAILED after
# the navigator's recoveries.
name: corridor_blocked
description: a wall across the corridor at x 2.5; the east end cannot be reached
map: ../maps/cim_lab.yaml
seed: 1
time_limit_s: 120.0
start: {x: 1.0, y: 0.0, yaw: 0.0}
goals:
  - {x: 27.0, y: 0.0, yaw: 3.141592653589793}
goal_tolerance_m: 0.25
obstacles:
  - name: wall_across
    # 1.98 m of the corridor's 2 m (obstacles stay on free cells): 1 cm at each wall.
    shape: {type: box, size_x_m: 0.2, size_y_m: 1.98, height_m: 1.0}
    pose: {x: 2.6, y: 0.0}
