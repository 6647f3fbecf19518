# google-benchmark micro-benchmarks (NETCATCH_BUILD_BENCH). Not registered with ctest: speed is
# shown, never asserted. The end-to-end integrator benchmark is `netcatch bench net`.
find_package(benchmark REQUIRED)
add_executable(bench_rhs bench_rhs.cc)
target_link_libraries(bench_rhs PRIVATE netcatch_net benchmark::benchmark netcatch_warnings)
