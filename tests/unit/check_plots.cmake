# Plot scripts launched with an argument vector (common/launch.h): a run
# folder whose name holds a quote and a space gets its plots (the shell
# string given to std::system broke on it), and a failing script is
# reported with its own last error line, not a guess.
# Usage: cmake -DUSP=... -DPRM=inputs/chamber/test_small.prm -DOUT=DIR -P check_plots.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(short --set "Run/End time=0.12" --set "Run/Warm-up time=0.01" --set "Output/Make plots=true"
          --set "Output/Checkpoint interval=0")
set(dir "o'quote dir")
execute_process(COMMAND ${USP} chamber ${PRM} ${short} -o ${dir} WORKING_DIRECTORY ${OUT}
  OUTPUT_VARIABLE o ERROR_VARIABLE e RESULT_VARIABLE rc TIMEOUT 120)
if(NOT rc EQUAL 0 OR "${o}${e}" MATCHES "warning")
  message(FATAL_ERROR "usp chamber -o \"${dir}\": exit ${rc}\n${o}${e}")
endif()
foreach(png normal_velocity.png angle.png coverage.png)
  if(NOT EXISTS "${OUT}/${dir}/${png}")
    message(FATAL_ERROR "no ${png} in the folder \"${dir}\":\n${o}${e}")
  endif()
endforeach()

# A script that fails (an h5py that cannot be imported, put first on the
# Python path): the warning names the script's own error line and the log.
file(WRITE ${OUT}/broken/h5py.py "raise ImportError('h5py broken for the test')\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${OUT}/broken
    ${USP} chamber ${PRM} ${short} -o "${dir}" --overwrite WORKING_DIRECTORY ${OUT}
  OUTPUT_VARIABLE o ERROR_VARIABLE e RESULT_VARIABLE rc TIMEOUT 120)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "a failing plot script must not fail the run: exit ${rc}\n${o}${e}")
endif()
if(NOT "${o}${e}" MATCHES "warning: plots not drawn by [^\n]*plot_chamber.py: the script exited with 1: ImportError: h5py broken for the test; see o'quote dir/plot_chamber.log")
  message(FATAL_ERROR "the warning does not name the script's error:\n${o}${e}")
endif()
message(STATUS "plots: drawn into \"${dir}\"; a failing script named with its error")
