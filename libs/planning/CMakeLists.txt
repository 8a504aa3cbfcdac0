# amr_planning: the global planner's search (docs/planning.md): the cost model over a costmap,
# one planner interface with D* Lite (incremental) and A* (baseline, cross-check), and path
# smoothing. No DDS, no clock: amr_planner and `amr plan` feed it.
amr_add_library(amr_planning
  SOURCES
    src/grid_graph.cpp
    src/planner.cpp
    src/astar.cpp
    src/dstar_lite.cpp
    src/smoothing.cpp
    src/global_planner.cpp
  PUBLIC_DEPS
    amr::amr_costmap
    amr::amr_geometry
    amr::amr_grid
)
