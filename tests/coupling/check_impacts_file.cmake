# Pipeline/Impacts file (issue 21, items 2 and 3):
# 1. the reference run's chamber record read by file, under a scene whose
#    Chamber section says 30 s: the maps' impact densities and coverages
#    are the in-line run's (the record's own window and sample are used);
# 2. a chamber shot, or an impacts file's shot, of another diameter than
#    the impact model's is refused with exit 2 (--validate too).
file(REMOVE_RECURSE ${OUT})
set(record ${REFERENCE}/chamber/impacts.h5)
execute_process(COMMAND ${USP} pipeline ${PRM} -o ${OUT}/by_file --quiet
    --set "Pipeline/Impacts file=${record}" --set "Chamber/Run/End time=30"
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pipeline with the impacts file failed (${rc}): ${err}")
endif()
file(READ ${OUT}/by_file/summary.json new)
file(READ ${REFERENCE}/summary.json ref)
foreach(key sample_impacts map_impact_density_per_m2_s_max map_impact_density_per_m2_s_min
            map_coverage_max avrami_coverage_rate painted_coverage_rate map_time_to_target_coverage_s_min
            averaged_peak_residual_stress_Pa)
  string(JSON a GET "${new}" ${key})
  string(JSON b GET "${ref}" ${key})
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "${key}: read by file ${a}, in-line ${b} (the record's own window and sample?)")
  endif()
endforeach()

foreach(case "Chamber/Shot/Diameter=0.002" "Chamber/Shot/Density=7000")
  execute_process(COMMAND ${USP} pipeline ${PRM} --validate --set "${case}"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2 OR NOT "${out}${err}" MATCHES "Impact/Shot/D")
    message(FATAL_ERROR "--set ${case}: exit ${rc}, expected 2 naming the impact model's shot: ${out}${err}")
  endif()
endforeach()
execute_process(COMMAND ${USP} pipeline ${PRM} --validate --set "Pipeline/Impacts file=${record}"
    --set "Impact/Shot/Diameter=0.002" --set "Chamber/Shot/Diameter=0.002"
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT "${out}${err}" MATCHES "Impacts file")
  message(FATAL_ERROR "a 3 mm impacts file for a 2 mm impact model: exit ${rc}, expected 2: ${out}${err}")
endif()
message(STATUS "impacts file: same densities as in-line; other shot refused")
