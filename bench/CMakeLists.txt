# Google Benchmark: one control step (PD+ + RK4 plant step), generic vs closed-form 2-link, and
# the bare plant kernels. Run: robosync_bench_step --benchmark_min_time=1
add_executable(robosync_bench_step control_step_bench.cpp)
target_link_libraries(robosync_bench_step PRIVATE benchmark::benchmark robosync::plants robosync::control
                                                  robosync_warnings)

if(ROBOSYNC_BUILD_TESTS)
  # Smoke test only (each benchmark runs briefly): catches a bench that no longer builds or crashes.
  add_test(NAME bench_control_step_smoke COMMAND robosync_bench_step --benchmark_min_time=0.01)
  set_tests_properties(bench_control_step_smoke PROPERTIES LABELS bench)
endif()
