# Installs usp into a temporary prefix and checks, from another folder,
# that the installed binary reads every subcommand's default scene from
# PREFIX/share/usp/inputs (the one source of each default scene; issue 17.5).
#   -DBUILD=build dir -DPREFIX=install prefix -DWORKDIR=a folder to run in
file(REMOVE_RECURSE ${PREFIX})
file(MAKE_DIRECTORY ${WORKDIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD} --prefix ${PREFIX}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc}): ${out}${err}")
endif()
foreach(sub chamber impact impact3d patch pipeline measure calibrate)
  execute_process(COMMAND ${PREFIX}/bin/usp ${sub} --validate WORKING_DIRECTORY ${WORKDIR}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "installed 'usp ${sub} --validate' exited ${rc}: ${out}${err}")
  endif()
  string(FIND "${out}" "${PREFIX}/bin/../share/usp/inputs/" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "installed 'usp ${sub}' did not read its default scene from the prefix: ${out}")
  endif()
endforeach()
# The data folder can be named explicitly; a wrong one is refused, clearly.
execute_process(COMMAND ${CMAKE_COMMAND} -E env USP_DATA_DIR=${WORKDIR} ${PREFIX}/bin/usp chamber --validate
  WORKING_DIRECTORY ${WORKDIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "USP_DATA_DIR=.*holds no inputs/chamber/study_5g.prm")
  message(FATAL_ERROR "a wrong USP_DATA_DIR was not refused clearly (${rc}): ${out}${err}")
endif()
message(STATUS "installed usp reads its default scenes from ${PREFIX}/share/usp/inputs")
