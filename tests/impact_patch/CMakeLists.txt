# Multi-impact patch (issue 6): one ctest entry per test. Own main (MPI is
# initialised before GoogleTest runs).
add_executable(test_impact_patch test_impact_patch.cc)
target_link_libraries(test_impact_patch PRIVATE usp_impact_patch GTest::gtest)
usp_deal_ii_target(test_impact_patch)
target_compile_options(test_impact_patch PRIVATE ${USP_WARNINGS})
foreach(_t OneImpactMatchesAxisymmetric SecondImpactAtSamePointDoesLessPlasticWork)
  add_test(NAME impact_patch.${_t} COMMAND test_impact_patch --gtest_filter=ImpactPatch.${_t})
  set_tests_properties(impact_patch.${_t} PROPERTIES LABELS physics TIMEOUT 600)
endforeach()
foreach(_t IsotropicCounterpartHasTheSameMonotonicCurve SequenceMappingAndBadInput)
  add_test(NAME impact_patch.${_t} COMMAND test_impact_patch --gtest_filter=ImpactPatch.${_t})
  set_tests_properties(impact_patch.${_t} PROPERTIES LABELS unit TIMEOUT 120)
endforeach()
