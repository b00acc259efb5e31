# Benchmarks: programs that print figures (never tests).
add_subdirectory(dynamics)
add_subdirectory(impact_fe)
# bench/coupling/bench_pipeline.py drives build/usp (nothing to build).
add_subdirectory(impact_3d)
