# 'Pipeline/Wall time budget' (issue 21.17): a budget of 1e-3 s is spent
# by the chamber already, so the run stops after its first impact-model
# run with exit code 0, summary.json says complete: false and
# budget_exhausted: "wall time" and carries no figure, the node file stays;
# `--restart` without the budget reuses it and gives the uninterrupted
# run's numbers (the end-to-end run is the reference).
include(${CMAKE_CURRENT_LIST_DIR}/resumed_run.cmake)
file(REMOVE_RECURSE ${OUT})
file(READ ${REFERENCE}/summary.json ref)
execute_process(COMMAND ${USP} pipeline ${PRM} -o ${OUT} --quiet --set "Pipeline/Wall time budget=1e-3"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "a spent budget gave exit code ${rc}, expected 0:\n${out}\n${err}")
endif()
file(READ ${OUT}/summary.json stopped)
string(JSON complete GET "${stopped}" complete)
string(JSON why GET "${stopped}" budget_exhausted)
if(complete OR NOT why STREQUAL "wall time")
  message(FATAL_ERROR "the stopped run's summary does not say so:\n${stopped}")
endif()
string(JSON peak ERROR_VARIABLE no_peak GET "${stopped}" averaged_peak_residual_stress_Pa)
if(NOT no_peak)
  message(FATAL_ERROR "the stopped run reports a figure: averaged_peak_residual_stress_Pa = ${peak}")
endif()
file(READ ${OUT}/log.txt log)
if(NOT log MATCHES "stopped early: 'Pipeline/Wall time budget'")
  message(FATAL_ERROR "no log message about the spent budget")
endif()
file(GLOB kept ${OUT}/nodes/node_*.h5)
list(LENGTH kept n_kept)
if(NOT n_kept EQUAL 1)
  message(FATAL_ERROR "${n_kept} node files kept, expected the one finished run")
endif()
execute_process(COMMAND ${USP} pipeline ${PRM} --restart ${OUT} --quiet RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "restart after the spent budget failed (${rc}): ${err}")
endif()
check_resumed_run(${OUT} "${ref}" ${n_kept})
message(STATUS "stopped after 1 node run; resumed to the uninterrupted run's numbers")
