# pytest of the Python package `netcatch` (label python). The package is found through PYTHONPATH:
# the build tree's bindings folder holds netcatch/ (the compiled netcatch._core beside the pure-Python
# modules copied from bindings/python/netcatch); the data folder is the source tree's (compiled into
# core). NETCATCH_CLI lets tests run the `netcatch` CLI (the tests that need it are skipped when that
# program has not been built).
#
#   python.net_shot   the compiled API (net_shot, shoot, run, batch, envelope, vision, threads)
#   python.sim        netcatch.PursuitSim: stepping, state, commands, a pure-Python PLKF plugged in
#                     (test_sim.py; prints the callback cost)
#   python.shoot_map  netcatch.shoot_map (issue 14): a DataFrame equal to `netcatch shoot map`'s map.csv; bad grids
#                     (ConfigError naming the argument); apps/study_flips.py (D3) reproducing a small CLI map
#   python.package    the pure-Python modules (test_package.py: load_run / load_batch / load_shot
#                     tables against the files the CLI wrote, netcatch.plots); needs pandas and
#                     matplotlib (apps/bootstrap.sh installs them)
#   python.readme     python -m netcatch, the _core.pyi stub against the built module, the README's
#                     Python example (test_readme.py; pandas and matplotlib too)
#   python.sweep      netcatch.sweep: serial == 1-worker == 2-worker LocalCluster tables, a point ==
#                     netcatch.batch, failing trials as rows, bad input (test_sweep.py; needs
#                     dask[distributed], pyarrow, tqdm: apps/bootstrap.sh installs them)
#   python.envelope_engine  netcatch.envelope_build / envelope_validate on the Dask engine: the same table
#                     bytes and draws.csv as the CLI serially, on 1 and on 2 workers; failures, bad input
#                     (test_envelope_engine.py; needs dask[distributed])
#   python.studies    apps/study_speed_noise.py and apps/study_net_design.py at their CI size
#                     and apps/study_fire_error.py (issue 10) on one paper_field trial
#                     (test_studies.py): tables and pictures written, contents checked
#   python.pip_install  (label packaging, by hand: `ctest --test-dir build -L packaging`) `pip install .`
#                     and `pip install -e .` into fresh venvs with scikit-build-core, then the installed
#                     package used from outside the source tree (test_install.py; it compiles the whole
#                     project again, ~10 min of CPU without ccache: not in bootstrap.sh test's budget)
#   python.bench_sweep  (label bench, by hand) apps/bench_sweep.py, 1,000 trials sweep vs batch (ratios
#                     printed): a benchmark of minutes, not a check of the CI budget
set(_netcatch_py_env "PYTHONPATH=$<TARGET_FILE_DIR:netcatch_python>/.." "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
if(TARGET netcatch)
  list(APPEND _netcatch_py_env "NETCATCH_CLI=$<TARGET_FILE:netcatch>")
endif()
# python.net_shot runs the files listed here, by name: pytest 9 does not apply --ignore-glob to the
# files under a folder argument, so the ignore list this entry had ran every file, test_install.py's
# two full compiles included. Every test_*.py must belong to one entry (checked below).
set(_netcatch_py_core_tests test_config.py test_envelope.py test_net_shot.py test_opening.py test_opening_sweep.py test_pursuit.py
    test_shoot.py test_threads.py test_vision.py test_schemas.py)
set(_netcatch_py_own_entry test_package.py test_sim.py test_readme.py test_sweep.py test_install.py test_studies.py
    test_shoot_map.py test_envelope_engine.py)
file(GLOB _netcatch_py_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/test_*.py")
foreach(_f IN LISTS _netcatch_py_files)
  if(NOT _f IN_LIST _netcatch_py_core_tests AND NOT _f IN_LIST _netcatch_py_own_entry)
    message(FATAL_ERROR "test/python/${_f} is run by no ctest entry: add it to _netcatch_py_core_tests "
                        "(python.net_shot) or give it an entry of its own in test/python/CMakeLists.txt")
  endif()
endforeach()
list(TRANSFORM _netcatch_py_core_tests PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
add_test(NAME python.net_shot
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider ${_netcatch_py_core_tests})
set_tests_properties(python.net_shot PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
add_test(NAME python.package
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider
          --basetemp "${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp-package"
          "${CMAKE_CURRENT_SOURCE_DIR}/test_package.py")
set_tests_properties(python.package PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
# Issue 14: netcatch.shoot_map against the CLI's map.csv.
add_test(NAME python.shoot_map
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_shoot_map.py")
set_tests_properties(python.shoot_map PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
add_test(NAME python.sim
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_sim.py")
set_tests_properties(python.sim PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
add_test(NAME python.readme
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_readme.py")
set_tests_properties(python.readme PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
add_test(NAME python.sweep
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py")
set_tests_properties(python.sweep PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
add_test(NAME python.envelope_engine
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_envelope_engine.py")
set_tests_properties(python.envelope_engine PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
# No PYTHONPATH (and not conftest.py, which imports netcatch): the package comes from the venvs it installs.
add_test(NAME python.pip_install
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -s -p no:cacheprovider --noconftest
          --basetemp "${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp-install" "${CMAKE_CURRENT_SOURCE_DIR}/test_install.py")
set_tests_properties(python.pip_install PROPERTIES
  LABELS packaging
  TIMEOUT 3600)
add_test(NAME python.studies
  COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/test_studies.py")
set_tests_properties(python.studies PROPERTIES
  LABELS python
  ENVIRONMENT "${_netcatch_py_env}"
  TIMEOUT 300)
# (label bench, by hand: `ctest --test-dir build -L bench`; not in bootstrap.sh test, whose label long
# runs in CI's budget) apps/bench_sweep.py: 1,000 trials on a 2-worker LocalCluster vs `netcatch batch --jobs 2`,
# wall and CPU ratios printed (not asserted: wall-clock); fails only when the sweep's rows differ from
# the batch's.
if(TARGET netcatch)
  add_test(NAME python.bench_sweep
    COMMAND "${Python_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/apps/bench_sweep.py" --cli "$<TARGET_FILE:netcatch>"
            --trials 1000 --workers 2)
  set_tests_properties(python.bench_sweep PROPERTIES
    LABELS bench
    ENVIRONMENT "${_netcatch_py_env}"
    TIMEOUT 1800)
endif()
