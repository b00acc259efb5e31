# Benchmarks: programs that print figures (never tests).
foreach(_dir dynamics impact_fe coupling)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
