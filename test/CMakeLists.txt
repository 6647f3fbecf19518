# Tests: ctest labels unit, validation, regression, python (as SUNDIALS labels them).
#   test/unit/      C++ GoogleTest: Jacobian vs finite differences, mass bookkeeping, conservation
#                   laws, convergence, integrator agreement (labels unit / validation)
#   test/cli/       the `netcatch` program: bad-config table, golden regression, install + consumer
#   test/python/    pytest of the pybind11 module (label python)
#   test/fuzz/      config fuzzers (the in-process one runs from test/unit; libFuzzer build by option)
find_package(GTest REQUIRED)
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter)
# LeakSanitizer's suppressions (OSMesa's process-wide frame buffers), for every test that may draw.
set(NETCATCH_LSAN_OPTIONS "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_osmesa.supp")
add_subdirectory(unit)
add_subdirectory(cli)
add_subdirectory(fuzz)
if(NETCATCH_BUILD_PYTHON)
  add_subdirectory(python)
endif()
