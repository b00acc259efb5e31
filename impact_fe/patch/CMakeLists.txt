# usp_impact_patch: the multi-impact patch model (issue 6;
# docs/theory_patch.md). One heavy translation unit (dim = 3, p4est +
# Trilinos). The command that strikes it with the chamber's impacts is
# coupling/patch/.
add_library(usp_impact_patch patch_model.cc)
usp_deal_ii_target(usp_impact_patch)
target_link_libraries(usp_impact_patch PUBLIC usp_impact_fe usp_common usp_prm)
target_include_directories(usp_impact_patch PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(usp_impact_patch PRIVATE ${USP_WARNINGS})
