# Two-way coupling: the chamber reruns with the impact model's restitution
# for the sample. The sample's restitution from the impact model (0.5-0.8
# for Al 2024 at 0.2-11 m/s) is well above the study's power law at the
# scene's velocities (0.6 (V/1 m/s)^(-1/4) = 0.38 at 6 m/s), so the shot
# must keep more energy: more impacts and a higher mean normal velocity.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${USP} pipeline ${PRM} --set "Pipeline/Restitution of the sample=from impact model"
  -o ${OUT} --quiet RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "two-way pipeline failed (${rc}): ${err}")
endif()
if(NOT EXISTS ${OUT}/chamber_coupled/impacts.h5)
  message(FATAL_ERROR "no chamber_coupled/impacts.h5")
endif()
file(READ ${OUT}/summary.json s)
string(JSON n1 GET "${s}" sample_impacts)
string(JSON n2 GET "${s}" two_way_sample_impacts)
string(JSON v1 GET "${s}" mean_normal_velocity_m_s)
string(JSON v2 GET "${s}" two_way_mean_normal_velocity_m_s)
if(NOT n2 GREATER n1)
  message(FATAL_ERROR "two-way coupling: ${n2} impacts, not more than the one-way ${n1}")
endif()
if(NOT v2 GREATER v1)
  message(FATAL_ERROR "two-way coupling: mean normal velocity ${v2} m/s, not above the one-way ${v1}")
endif()
message(STATUS "two-way: ${n1} -> ${n2} impacts, ${v1} -> ${v2} m/s")
