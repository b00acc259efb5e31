# usp_impact_fe: the single-impact finite element model (deal.II, dim = 2
# axisymmetric). Few translation units on purpose: deal.II headers are slow.
add_library(usp_impact_fe
  impact_parameters.cc
  j2_plasticity.cc
  impact_model.cc
  impact_command.cc)
usp_deal_ii_target(usp_impact_fe)
target_link_libraries(usp_impact_fe PUBLIC usp_common usp_prm)
target_include_directories(usp_impact_fe PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(usp_impact_fe PRIVATE ${USP_WARNINGS})
target_compile_definitions(usp_impact_fe PRIVATE USP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
