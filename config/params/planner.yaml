# amr_planner (docs/planning.md, The amr_planner node): D* Lite on /global_costmap/costmap and its
# updates, goals from /goal_pose (RViz) and planner/goal (the navigator), /plan and
# planner/status. Units are in the names; every key: docs/parameters.md.
planner:
  ros__parameters:
    global_frame: map
    robot_base_frame: base_footprint
    algorithm: dstar  # or astar (the baseline)
    cost_weight: 3.0  # edge cost = step x (1 + cost_weight x cost / 252)
    allow_unknown: false
    max_rate_hz: 10.0  # replans after costmap changes at most this often
    full_replan_period_s: 5.0
    goal_tolerance_m: 0.25
    switch_margin_ratio: 0.1
    smoothing: true
