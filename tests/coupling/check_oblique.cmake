# Oblique impacts through the 3D model (Pipeline/Oblique impacts/Model =
# criterion) on the test scene, on a coarse 3D mesh: the run must say how
# many impacts took which model (the count of the recorded angles above the
# threshold), its averaged profile must be the axisymmetric average plus the
# change recomputed from the 3D grid (CHECKER, the same program as
# pipeline.average_check), and a restart must reuse every 3D run and give
# the same averaged peak.
set(_obl --set "Pipeline/Oblique impacts/Model=criterion"
         --set "Pipeline/Oblique impacts/Threshold angle=40"
         --set "Pipeline/Oblique impacts/Angle nodes=1"
         --set "Pipeline/Oblique impacts/Cells per contact radius=2")
file(REMOVE_RECURSE ${OUT} ${OUT}_restart)
execute_process(COMMAND ${USP} pipeline ${PRM} ${_obl} -o ${OUT} --quiet RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "run failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${CHECKER} ${OUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the averaged profile with the 3D change does not recompute:\n${out}")
endif()
if(NOT out MATCHES "PipelineOblique.ChangeRecomputedFromTheGrid \\(" OR out MATCHES "SKIPPED")
  message(FATAL_ERROR "the oblique check did not run:\n${out}")
endif()
file(READ ${OUT}/summary.json s)
string(JSON n3 GET "${s}" impacts_three_d)
string(JSON na GET "${s}" impacts_axisymmetric)
string(JSON n GET "${s}" sample_impacts)
string(JSON runs GET "${s}" three_d_runs)
string(JSON peak GET "${s}" averaged_peak_residual_stress_Pa)
string(JSON peak_axi GET "${s}" axisymmetric_peak_residual_stress_Pa)
math(EXPR total "${n3} + ${na}")
if(n3 LESS 1 OR NOT total EQUAL n OR NOT runs EQUAL 4)
  message(FATAL_ERROR "impacts 3D ${n3} + axisymmetric ${na} of ${n}, ${runs} 3D runs (expected 2 x (1 + 1))")
endif()
if(peak EQUAL peak_axi)
  message(FATAL_ERROR "the 3D change left the averaged peak unchanged (${peak} Pa)")
endif()
execute_process(COMMAND ${USP} pipeline ${PRM} ${_obl} -o ${OUT}_restart --restart ${OUT} --quiet
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "restart failed (${rc}): ${err}")
endif()
file(READ ${OUT}_restart/summary.json r)
string(JSON runs_r GET "${r}" three_d_runs)
string(JSON reused_r GET "${r}" three_d_runs_reused)
string(JSON peak_r GET "${r}" averaged_peak_residual_stress_Pa)
if(NOT runs_r EQUAL 0 OR NOT reused_r EQUAL 4 OR NOT peak_r STREQUAL peak)
  message(FATAL_ERROR "restart: ${runs_r} 3D runs computed, ${reused_r} reused, peak ${peak_r} against ${peak}")
endif()
message(STATUS "oblique: ${n3} of ${n} impacts in 3D, averaged peak ${peak} Pa (axisymmetric ${peak_axi} Pa)")
