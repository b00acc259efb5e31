# Impact model: unit tests (seconds) and the validation of issue 4
# (physics, about 3-4 minutes in Release on one core).
usp_add_gtest(test_impact_unit unit SOURCES test_impact_unit.cc LIBS usp_impact_fe TIMEOUT 120)
usp_deal_ii_target(test_impact_unit)
target_compile_definitions(test_impact_unit PRIVATE USP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
usp_add_gtest(test_impact_physics physics SOURCES test_impact_physics.cc LIBS usp_impact_fe TIMEOUT 600)
usp_deal_ii_target(test_impact_physics)

if(TARGET usp)
  usp_add_regression_test(impact_default impact ${CMAKE_SOURCE_DIR}/inputs/impact/regression.prm regression)
endif()
