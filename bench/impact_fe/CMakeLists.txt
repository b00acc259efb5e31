add_executable(bench_impact bench_impact.cc)
target_link_libraries(bench_impact PRIVATE usp_impact_fe)
usp_deal_ii_target(bench_impact)
target_compile_options(bench_impact PRIVATE ${USP_WARNINGS})
