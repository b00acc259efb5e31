# "Restart equals uninterrupted run" through the command line: run A to 2 s;
# run B to 1.2 s (checkpoints at 0.5 and 1 s); continue B with --restart to
# 2 s; the --test-output summaries must be identical, and so must the impacts
# (the summary holds their count and moments to 6 digits).
set(common ${PRM} --set "Output/Checkpoint interval=0.5" --set "Output/Make plots=false")
file(REMOVE_RECURSE ${OUT}/a ${OUT}/b)
file(MAKE_DIRECTORY ${OUT})
execute_process(COMMAND ${USP} chamber ${common} --set "Run/End time=2" -o ${OUT}/a --test-output
  OUTPUT_FILE ${OUT}/a.txt RESULT_VARIABLE rc1)
execute_process(COMMAND ${USP} chamber ${common} --set "Run/End time=1.2" -o ${OUT}/b
  OUTPUT_QUIET RESULT_VARIABLE rc2)
execute_process(COMMAND ${USP} chamber ${common} --set "Run/End time=2" --restart ${OUT}/b --test-output
  OUTPUT_FILE ${OUT}/b.txt RESULT_VARIABLE rc3)
if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0 OR NOT rc3 EQUAL 0)
  message(FATAL_ERROR "usp chamber exited with ${rc1} / ${rc2} / ${rc3}")
endif()
file(READ ${OUT}/a.txt a)
file(READ ${OUT}/b.txt b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "restarted run differs:\n--- uninterrupted\n${a}\n--- restarted\n${b}")
endif()
