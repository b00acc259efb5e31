# Included by the pipeline's restart checks: check_resumed_run(OUT REF N_KEPT)
# reads OUT/summary.json of a run resumed with --restart, requires that it
# reused at least N_KEPT impact-model runs and that its averaged figures
# equal those of the uninterrupted run's summary REF (its JSON text).
function(check_resumed_run out ref n_kept)
  file(READ ${out}/summary.json new)
  string(JSON reused GET "${new}" impact_model_runs_reused)
  if(reused LESS n_kept)
    message(FATAL_ERROR "restart reused ${reused} runs, but ${n_kept} finished nodes were on disk")
  endif()
  foreach(key averaged_peak_residual_stress_Pa averaged_compressive_depth_m sample_impacts velocity_nodes)
    string(JSON a GET "${new}" ${key})
    string(JSON b GET "${ref}" ${key})
    if(NOT a STREQUAL b)
      message(FATAL_ERROR "${key}: resumed ${a}, uninterrupted ${b}")
    endif()
  endforeach()
  set(reused ${reused} PARENT_SCOPE)
endfunction()
