# amr_localization: the localizer's parts on synthetic maps, then the acceptance drives through
# the closed-loop harness (cim_lab, office, narrow_passage).
amr_add_test(test_localization
  SOURCES test_monte_carlo_localizer.cpp test_localization_sim.cpp
  DEPS amr::amr_localization amr::amr_fusion amr::amr_harness amr::amr_robot_model
  TIMEOUT 300)
