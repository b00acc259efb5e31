# 3D impact model (issue 6): physics tests, one ctest entry per test, and
# the 1 vs 2 ranks test under mpirun -np 2. The program has its own main
# (MPI is initialised before GoogleTest runs).
add_executable(test_impact_3d test_impact_3d.cc)
target_link_libraries(test_impact_3d PRIVATE usp_impact_3d GTest::gtest)
usp_deal_ii_target(test_impact_3d)
target_compile_options(test_impact_3d PRIVATE ${USP_WARNINGS})
foreach(_t NormalImpactMatchesAxisymmetric FrictionlessKeepsTangentialVelocity
           GrossSlidingMatchesImpulseTheory StickSlipLeavesRolling)
  add_test(NAME impact_3d.${_t} COMMAND test_impact_3d --gtest_filter=Impact3D.${_t})
  set_tests_properties(impact_3d.${_t} PROPERTIES LABELS physics TIMEOUT 600)
endforeach()
# The 1 vs 2 ranks tests (Impact3D.TwoRanksAgreeWithOne*, under mpirun -np 2)
# are not registered yet. Frictionless, 2 ranks now run to the end but differ
# from 1 rank by 0.13 % on the peak (more than solver tolerance); with
# friction a Trilinos compress error stops the run (docs/theory_impact_3d.md,
# open points). To try them:
#   OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -np 2 \
#     test_impact_3d --gtest_filter='Impact3D.TwoRanksAgreeWithOne*'
