# The office map's main corridor (2 m wide, 28 m long): a person (cylinder r 0.25 m, 1.7 m tall)
# walks at 1.0 m/s along it, 0.5 m north of the centre line, towards the robot and back
# (x 24 -> 4 -> 24, 40 s loop). The robot (0.58 m wide) on the centre line overlaps the person's
# lane: it has to move over to the south half (1.25 m free beside the person) to pass.
name: office_person
description: office map, a person walking the main corridor head-on at 1.0 m/s (40 s loop)
map: ../maps/office.yaml
seed: 6
time_limit_s: 120.0
start: {x: 1.0, y: 9.0, yaw: 0.0}
goals:
  - {x: 27.0, y: 9.0, yaw: 3.141592653589793}
goal_tolerance_m: 0.25
obstacles:
  - name: person
    shape: {type: cylinder, radius_m: 0.25, height_m: 1.7}
    pose: {x: 24.0, y: 9.5}
    motion:
      type: keyframes
      loop: true
      keyframes:
        - {t_s: 0.0, x: 24.0, y: 9.5}
        - {t_s: 20.0, x: 4.0, y: 9.5}
        - {t_s: 40.0, x: 24.0, y: 9.5}
