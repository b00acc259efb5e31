# usp_impact_patch: the multi-impact patch (issue 6; docs/theory_patch.md).
# One heavy translation unit (the 3D model, dim = 3, p4est + Trilinos) and
# the command (parameters, sequence, references, outputs).
add_library(usp_impact_patch patch_model.cc patch_command.cc)
usp_deal_ii_target(usp_impact_patch)
target_link_libraries(usp_impact_patch PUBLIC usp_coupling usp_impact_fe usp_common usp_prm)
target_include_directories(usp_impact_patch PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(usp_impact_patch PRIVATE ${USP_WARNINGS})
target_compile_definitions(usp_impact_patch PRIVATE USP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
