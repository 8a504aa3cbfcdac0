# The cim_lab corridor with nothing in it: the localization drives (tests/localization).
name: cim_lab_empty
description: cim_lab without obstacles; the corridor down and back
map: ../../config/maps/cim_lab.yaml
seed: 7
time_limit_s: 600.0
start: {x: 1.0, y: 0.0, yaw: 0.0}
goals:
  - {x: 27.0, y: 0.0, yaw: 3.141592653589793}
goal_tolerance_m: 0.25
obstacles: []
