# Runs `usp ARGS` in WORKDIR and checks its exit code and that its output
# (stdout + stderr) matches REGEX.
file(MAKE_DIRECTORY ${WORKDIR})
set(args ${ARGS}) # a CMake list: one element per argument...
list(LENGTH args n_args)
if(n_args EQUAL 1)
  separate_arguments(args UNIX_COMMAND "${ARGS}") # ...or one shell-like string
endif()
execute_process(COMMAND ${USP} ${args} WORKING_DIRECTORY ${WORKDIR}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 100)
set(all "${out}${err}")
if(NOT rc STREQUAL "${EXIT}")
  message(FATAL_ERROR "usp ${ARGS}: exit code ${rc}, expected ${EXIT}\n${all}")
endif()
if(NOT all MATCHES "${REGEX}")
  message(FATAL_ERROR "usp ${ARGS}: output does not match '${REGEX}':\n${all}")
endif()
if(EXIT EQUAL 2 AND all MATCHES "(Stacktrace|An error occurred in line|terminate called)")
  message(FATAL_ERROR "usp ${ARGS}: bad input must give one clear message, not a dump:\n${all}")
endif()
