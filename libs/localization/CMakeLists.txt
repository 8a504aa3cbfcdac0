# Monte Carlo localization in a known occupancy grid (no DDS, no clock).
amr_add_library(amr_localization
  SOURCES
    src/monte_carlo_localizer.cpp
  PUBLIC_DEPS
    amr::amr_geometry
    amr::amr_maps
)
