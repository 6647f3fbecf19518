# pytest of the pybind11 module `netcatch` (label python). The module is found through PYTHONPATH,
# the folder of the built extension; the data folder is the source tree's (compiled into core).
# NETCATCH_CLI lets one test compare error messages with the `netcatch net` CLI (skipped when that
# program has not been built).
set(_netcatch_py_env "PYTHONPATH=$<TARGET_FILE_DIR:netcatch_python>" "PYTHONDONTWRITEBYTECODE=1")
if(TARGET netcatch)
  list(APPEND _netcatch_py_env "NETCATCH_CLI=$<TARGET_FILE:netcatch>")
endif()
add_test(NAME python.net_shot
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}")
set_tests_properties(python.net_shot PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
