# google-benchmark micro-benchmarks (NETCATCH_BUILD_BENCH). Not registered with ctest: speed is
# shown, never asserted. The end-to-end integrator benchmark is `netcatch bench net`.
find_package(benchmark REQUIRED)
add_executable(bench_rhs bench_rhs.cc)
target_link_libraries(bench_rhs PRIVATE netcatch_net benchmark::benchmark netcatch_warnings)
# Estimators of the pursuit loop: one estimation step of 4 pursuers per method, and the RMSE table
# of every method on the paper_sim stream (a program that prints, not a benchmark).
add_executable(estimation_table estimation_table.cc)
target_link_libraries(estimation_table PRIVATE netcatch_pursuit netcatch_warnings)
add_executable(bench_estimation bench_estimation.cc)
target_link_libraries(bench_estimation PRIVATE netcatch_pursuit benchmark::benchmark netcatch_warnings)
