# Google Benchmark programs. Run: build/bench/sim_bench [--benchmark_repetitions=5]
add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE cascade_rollout benchmark::benchmark cascade_warnings)
target_compile_definitions(sim_bench PRIVATE CASCADE_BENCH_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  CASCADE_BENCH_POLICIES_DIR="${PROJECT_SOURCE_DIR}/policies")
