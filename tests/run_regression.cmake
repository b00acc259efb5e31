# Runs one regression scene and compares its --test-output with the
# expected file by numdiff. Set USP_REGENERATE=1 in the environment to
# rewrite the expected file instead (then review the diff).
file(REMOVE_RECURSE ${OUT})
get_filename_component(_parent ${OUT} DIRECTORY)
file(MAKE_DIRECTORY ${_parent})
# EXTRA and NUMDIFF_ARGS arrive as CMake lists.
set(EXTRA_ARGS ${EXTRA})
execute_process(COMMAND ${USP} ${SUB} ${PRM} --test-output -o ${OUT} ${EXTRA_ARGS}
  OUTPUT_FILE ${OUT}.output ERROR_FILE ${OUT}.stderr RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  file(READ ${OUT}.stderr err)
  message(FATAL_ERROR "usp ${SUB} ${PRM} exited with ${rc}:\n${err}")
endif()
if(DEFINED ENV{USP_REGENERATE})
  configure_file(${OUT}.output ${EXPECTED} COPYONLY)
  message(STATUS "regenerated ${EXPECTED}")
  return()
endif()
if(NOT EXISTS ${EXPECTED})
  message(FATAL_ERROR "no expected output ${EXPECTED} (run with USP_REGENERATE=1 once and review it)")
endif()
set(ND ${NUMDIFF_ARGS})
execute_process(COMMAND numdiff -q ${ND} ${EXPECTED} ${OUT}.output RESULT_VARIABLE diff_rc)
if(NOT diff_rc EQUAL 0)
  execute_process(COMMAND numdiff ${ND} ${EXPECTED} ${OUT}.output OUTPUT_VARIABLE d)
  message(FATAL_ERROR "output differs from ${EXPECTED}:\n${d}")
endif()
