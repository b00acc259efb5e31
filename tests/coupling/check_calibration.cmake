# The calibrated parameters' uncertainty in the error budget
# (Pipeline/Calibration uncertainty, coupling/calibration_uncertainty.h):
#  - bad input (an unknown entry, a deviation leaving V0's range) is refused,
#    exit code 2, naming the entries;
#  - std 0 (REFERENCE, the end-to-end run): no calibration part;
#  - std = V0/4: the central result is REFERENCE's, the budget gains exactly
#    the calibration part (> 0), and the shifted chambers are those of two
#    plain pipeline runs at V0 -+ std (same impacts, same mean velocity); their
#    averaged peaks agree within TOL_PEAK (the plain runs choose their own
#    velocity nodes: interpolation differences, Tolerance = 0.1 in the scene).
set(TOL_PEAK 0.03)
file(READ ${REFERENCE}/summary.json ref)
string(JSON dummy ERROR_VARIABLE no_key GET "${ref}" calibration_relative_error)
if(NOT no_key)
  message(FATAL_ERROR "std 0: summary.json has calibration_relative_error")
endif()
file(READ ${REFERENCE}/parameters.prm prm)
string(REGEX MATCH "set V0 shot *= *([0-9.eE+-]+)" _ "${prm}")
set(v0 ${CMAKE_MATCH_1})
execute_process(COMMAND python3 -c "v=${v0}; print(repr(v/4), repr(v-v/4), repr(v+v/4))"
  OUTPUT_VARIABLE vals OUTPUT_STRIP_TRAILING_WHITESPACE)
separate_arguments(vals)
list(GET vals 0 std)
list(GET vals 1 v_minus)
list(GET vals 2 v_plus)
set(S "Pipeline/Calibration uncertainty")

# Bad input.
execute_process(COMMAND ${USP} pipeline ${PRM} --validate --set "${S}/Parameters=Restitution/V0 shot, Restitution/V9 top"
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT rc EQUAL 2 OR NOT "${err}${out}" MATCHES "Restitution/V9 top")
  message(FATAL_ERROR "unknown entry: rc ${rc}, ${err}${out}")
endif()
execute_process(COMMAND ${USP} pipeline ${PRM} --validate --set "${S}/Standard deviation=${v0}"
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT rc EQUAL 2 OR NOT "${err}${out}" MATCHES "Standard deviation" OR NOT "${err}${out}" MATCHES "Chamber/Restitution/V0 shot")
  message(FATAL_ERROR "std = V0: rc ${rc}, ${err}${out}")
endif()

# The contribution.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${USP} pipeline ${PRM} --set "${S}/Standard deviation=${std}" -o ${OUT}/cal --quiet
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pipeline with std ${std} failed (${rc}): ${err}")
endif()
file(READ ${OUT}/cal/summary.json cal)
string(JSON e GET "${cal}" calibration_relative_error)
string(JSON total GET "${cal}" estimated_relative_error)
string(JSON total0 GET "${ref}" estimated_relative_error)
string(JSON peak GET "${cal}" averaged_peak_residual_stress_Pa)
string(JSON peak0 GET "${ref}" averaged_peak_residual_stress_Pa)
foreach(side minus plus)
  file(READ ${OUT}/cal/chamber_calibration_${side}/summary.json dummy) # the shifted chamber's folder
  string(JSON p_${side} GET "${cal}" calibration_${side}_averaged_peak_residual_stress_Pa)
  string(JSON n_${side} GET "${cal}" calibration_${side}_sample_impacts)
  string(JSON cv_${side} GET "${cal}" calibration_${side}_mean_normal_velocity_m_s)
endforeach()
file(READ ${OUT}/cal/report.md md)
if(NOT md MATCHES "calibrated chamber parameters" OR NOT md MATCHES "Calibration uncertainty")
  message(FATAL_ERROR "report.md lacks the calibration part")
endif()

foreach(side minus plus)
  set(args)
  foreach(surface shot wall top bot)
    list(APPEND args --set "Chamber/Restitution/V0 ${surface}=${v_${side}}")
  endforeach()
  execute_process(COMMAND ${USP} pipeline ${PRM} ${args} -o ${OUT}/${side} --quiet RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pipeline at V0 ${v_${side}} failed (${rc}): ${err}")
  endif()
  file(READ ${OUT}/${side}/summary.json m)
  string(JSON mp_${side} GET "${m}" averaged_peak_residual_stress_Pa)
  string(JSON mn_${side} GET "${m}" sample_impacts)
  string(JSON mv_${side} GET "${m}" mean_normal_velocity_m_s)
endforeach()

execute_process(COMMAND python3 -c "
import sys
e,total,total0,peak,peak0=${e},${total},${total0},${peak},${peak0}
p={'minus':${p_minus},'plus':${p_plus}}; mp={'minus':${mp_minus},'plus':${mp_plus}}
n={'minus':${n_minus},'plus':${n_plus}}; mn={'minus':${mn_minus},'plus':${mn_plus}}
v={'minus':${cv_minus},'plus':${cv_plus}}; mv={'minus':${mv_minus},'plus':${mv_plus}}
bad=[]
if not e>0: bad.append('calibration_relative_error %g not > 0'%e)
if abs(peak-peak0)>1e-9*abs(peak0): bad.append('central peak %g != reference %g'%(peak,peak0))
if abs(total-(total0+e))>1e-9: bad.append('total %g != reference %g + %g'%(total,total0,e))
for s in p:
  if n[s]!=mn[s] or abs(v[s]-mv[s])>1e-12*mv[s]: bad.append('%s chamber: %d impacts %.9g m/s, plain run %d %.9g'%(s,n[s],v[s],mn[s],mv[s]))
  if abs(p[s]-mp[s])>${TOL_PEAK}*abs(mp[s]): bad.append('%s peak %g, plain run %g'%(s,p[s],mp[s]))
em=abs(mp['plus']-mp['minus'])/(2*abs(peak0))
print('calibration error %.4g (plain runs %.4g); peaks -/+ %.4g %.4g MPa (plain %.4g %.4g)'%(e,em,p['minus']/1e6,p['plus']/1e6,mp['minus']/1e6,mp['plus']/1e6))
if bad: print('; '.join(bad)); sys.exit(1)
" RESULT_VARIABLE rc OUTPUT_VARIABLE res)
message(STATUS "${res}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "calibration uncertainty check failed")
endif()
