# ntrailer_bench: every Google Benchmark suite in one binary, with a closing table of the
# ratios the performance targets are stated in. Not part of the test suite's pass/fail.
#   build/release/bench/ntrailer_bench            # 5 repetitions, medians
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

add_executable(ntrailer_bench
  bench_main.cpp
  bench_step.cpp
  bench_guard.cpp
  bench_joint_filter.cpp
  bench_compare.cpp
  bench_plant.cpp
  bench_sweep.cpp
  bench_cli.cpp
  bench_nmpc.cpp
  bench_physics.cpp)
target_link_libraries(ntrailer_bench PRIVATE ntrailer::ntrailer benchmark::benchmark
                      Threads::Threads ntrailer_warnings)
# cli_e4/process starts the CLI built alongside.
target_compile_definitions(ntrailer_bench PRIVATE NTRAILER_CLI_PATH="$<TARGET_FILE:ntrailer_cli>")
add_dependencies(ntrailer_bench ntrailer_cli)
