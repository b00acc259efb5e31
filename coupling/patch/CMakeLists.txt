# usp_patch_command: `usp patch` (docs/theory_patch.md), the chamber's
# impact sequence on the 3D patch model (impact_fe/patch/): parameters,
# run (sequence, checkpoints, references) and outputs.
add_library(usp_patch_command patch_parameters.cc patch_run.cc patch_output.cc patch_command.cc)
usp_deal_ii_target(usp_patch_command)
target_link_libraries(usp_patch_command PUBLIC usp_coupling usp_impact_patch usp_impact_fe usp_common usp_prm)
target_include_directories(usp_patch_command PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(usp_patch_command PRIVATE ${USP_WARNINGS})
target_compile_definitions(usp_patch_command PRIVATE USP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
