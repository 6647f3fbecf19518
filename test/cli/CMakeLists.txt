# CLI tests (label regression): the `netcatch` program end to end, and the install tree as a
# CMake package.
#
#   cli.bad_config        the bad-input table: exit 2, message naming the key path, no output folder
#   cli.good_run          a short good shot: the 4 outputs, their formats, reproducibility
#   cli.timeout           solver.timeout: exit 3, status timeout, partial trajectory kept
#   cli.golden            corners.csv against test/cli/golden/ (regenerate: NETCATCH_REGEN_GOLDEN=1,
#                         see the top of test_cli.py)
#   cli.ensemble          the explicit shot's ensemble golden through the opening (test_ensemble_cli.py)
#   cli.cvode_golden      an Adams shot to 0.25 s within 5 x its chaos floor (test_cvode_golden_cli.py)
#   cli.atomic            kill / disk-full / re-run tests of the --out folder (test_atomic_cli.py)
#   cli.install_consumer  cmake --install into a temporary prefix, then build and run test/consumer
#                         against it with find_package(netcatch)
#
# Each cli.<group> ctest runs the functions test_<group>_* of test_cli.py (pytest exits non-zero
# when a selection collects nothing, so a renamed group fails loudly).

# One ctest per group of a pytest file: cli.<group> runs its functions test_<group>_*.
function(netcatch_cli_tests file)
  foreach(group ${ARGN})
    add_test(NAME cli.${group}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -c "${CMAKE_CURRENT_SOURCE_DIR}/pytest.ini"
              --rootdir "${CMAKE_CURRENT_SOURCE_DIR}"
              --basetemp "${CMAKE_CURRENT_BINARY_DIR}/pytest-tmp-${group}"
              -k "test_${group}_" "${CMAKE_CURRENT_SOURCE_DIR}/${file}"
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    set(_labels regression)
    if(group IN_LIST NETCATCH_SANITIZE_CLI)
      list(APPEND _labels sanitize)
    endif()
    set_tests_properties(cli.${group} PROPERTIES
      LABELS "${_labels}"
      TIMEOUT 600
      ENVIRONMENT "NETCATCH_BIN=$<TARGET_FILE:netcatch>;PYTHONDONTWRITEBYTECODE=1;${NETCATCH_LSAN_OPTIONS}")
  endforeach()
endfunction()

# Issue 13 D5: the CLI groups that also carry the label `sanitize`: `bootstrap.sh test` runs them in
# the sanitizer tree (ASan + UBSan) as well, with the fuzzer below at 200 cases. The bad-input tables
# of every command, a good shot with its outputs, the golden, the timeout and the usage / argument
# checks: the paths a user's mistake takes. Not the groups whose full-net shots or batches run
# ~20x slower there (pursuit_run / pursuit_batch / batch_jobs: a 600 s timeout under ASan).
set(NETCATCH_SANITIZE_CLI bad_config good_run timeout golden pursuit_bad shoot_bad calibrate_bad usage
    batch_args map_bad)

netcatch_cli_tests(test_cli.py bad_config good_run timeout golden)
# The ensemble golden through the full opening (mean and spread of 128 launch twins to 0.3 s).
netcatch_cli_tests(test_ensemble_cli.py ensemble)
# The CVODE (Adams) golden through the opening, tolerance = 5 x the measured chaos floor (one shot, ~6 s CPU).
netcatch_cli_tests(test_cvode_golden_cli.py cvode_golden)
# NETCATCH_REGEN_GOLDEN=1 rewrites the goldens and checks nothing: reported as skipped, never passed.
set_tests_properties(cli.golden cli.ensemble cli.cvode_golden PROPERTIES SKIP_REGULAR_EXPRESSION "NETCATCH_REGEN_GOLDEN: regenerated")

# The consumer links the installed static libraries: a sanitizer build needs the sanitizer
# runtime in the consumer too.
set(_consumer_flags "")
if(NETCATCH_SANITIZE)
  set(_consumer_flags "-fsanitize=address,undefined")
endif()
add_test(NAME cli.install_consumer
  COMMAND ${CMAKE_COMMAND}
          -DNETCATCH_BUILD_DIR=${CMAKE_BINARY_DIR}
          -DCONSUMER_SOURCE_DIR=${PROJECT_SOURCE_DIR}/test/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
          -DGENERATOR=${CMAKE_GENERATOR}
          -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
          -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
          -DBUILD_TYPE=$<IF:$<BOOL:${CMAKE_BUILD_TYPE}>,${CMAKE_BUILD_TYPE},Release>
          "-DCXX_FLAGS=${_consumer_flags}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(cli.install_consumer PROPERTIES
  LABELS regression
  TIMEOUT 600)

# The pursuit loop (`netcatch run`, `netcatch batch`), the shot at a target (`netcatch shoot`),
# the vision commands (render/ built) and the pursuit loop with vision bearings.
netcatch_cli_tests(test_pursuit_cli.py pursuit_bad pursuit_run pursuit_batch)
netcatch_cli_tests(test_shoot_cli.py shoot_bad shoot_good)
# Issue 9: opening.csv and the opening summary of stats.json (`netcatch net`, `netcatch shoot`).
netcatch_cli_tests(test_opening_cli.py opening)
# Issue 9 D5: `netcatch net calibrate` (bad measurements exit 2 naming the key; the shipped example fits).
netcatch_cli_tests(test_calibrate_cli.py calibrate_bad calibrate_good)
# Issue 13: usage, batch arguments, --jobs 1 vs 2, pursuit_default, the envelope CLI, bench smoke runs,
# faults (read-only / full file systems, a file in the way, a net shot that cannot fly).
netcatch_cli_tests(test_robust_cli.py usage batch_args batch_jobs pursuit_default envelope bench faults guards)
# Issue 13 D7: apps/report.py --quick (the README's measured tables from their commands, smoke sizes).
netcatch_cli_tests(test_report_cli.py report)
# Issue 13: outputs written whole or not at all (kills, disk full, re-runs; StagedDir).
netcatch_cli_tests(test_atomic_cli.py atomic)
if(TARGET netcatch_render)
  netcatch_cli_tests(test_vision_cli.py vision_bad_config vision_good_run vision_bench)
endif()
if(TARGET netcatch_vision_bridge)
  netcatch_cli_tests(test_vision_loop_cli.py vision_loop_bad vision_loop_run vision_loop_bench)
endif()

# The config fuzzer (issue 13, deliverable 1), test/fuzz/fuzz_cli.py: 1,000 mutated configs through
# every subcommand, each ending with exit 0/3, or 2 naming the key with nothing written; never a
# signal, exit 1 or a hang. Its own label `fuzz` (run by `bootstrap.sh test` with the rest; not by
# `ctest -L regression`). Cost: ~115 s of CPU (the process start of each case dominates), ~1 min
# wall on 2 idle cores; 19 min at load 13. A larger run by hand:
#   python3 test/fuzz/fuzz_cli.py --bin build/apps/netcatch --cases 10000 --seed 1 --jobs 2
# In the sanitizer tree (NETCATCH_SANITIZE) it runs 200 cases (the first 200 of the same seed) and also
# carries the label `sanitize`: a case costs ~0.4 s of CPU there against ~0.11 s (issue 13 D5).
# fuzz.cli names its commands: the 8 config commands (each command draws its cases from its own
# seeded stream, so a list change moves indices, not cases). `envelope replay` (a validation folder
# mutated) has its own ctest, fuzz.replay: 200 cases, ~15 s of CPU (label fuzz only).
if(NETCATCH_SANITIZE)
  set(_fuzz_cases 200)
  set(_fuzz_labels "fuzz;sanitize")
else()
  set(_fuzz_cases 1000)
  set(_fuzz_labels fuzz)
endif()
add_test(NAME fuzz.cli
  COMMAND ${Python_EXECUTABLE} "${PROJECT_SOURCE_DIR}/test/fuzz/fuzz_cli.py" --bin $<TARGET_FILE:netcatch>
          --cases ${_fuzz_cases} --seed 1 --jobs 2 --case-timeout 120
          --commands net,shoot,envelope_build,envelope_validate,run,batch,vision_eval,vision_dataset
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(fuzz.cli PROPERTIES LABELS "${_fuzz_labels}" TIMEOUT 3600
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;${NETCATCH_LSAN_OPTIONS}")
add_test(NAME fuzz.replay
  COMMAND ${Python_EXECUTABLE} "${PROJECT_SOURCE_DIR}/test/fuzz/fuzz_cli.py" --bin $<TARGET_FILE:netcatch>
          --cases 200 --seed 1 --jobs 2 --case-timeout 120 --commands envelope_replay
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(fuzz.replay PROPERTIES LABELS fuzz TIMEOUT 1800
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;${NETCATCH_LSAN_OPTIONS}")
# Every case an earlier fuzz_cli.py run failed (test/fuzz/regressions.json: the 44 of the 10,000-case
# run of 2026-12-24, 4 of the 9-command list, and #4192 / #5904 again on issue 9's physical net, where the
# split damping stage's work hung them, 2026-12-25; 34 were hangs): each must now end with exit
# 0/3, or 2 naming its key with nothing written, within 30 s (60 s under the sanitizers). ~2-5 s of
# CPU; in the default suite (label regression) and in the sanitizer tree.
if(NETCATCH_SANITIZE)
  set(_reg_labels "fuzz;regression;sanitize")
  set(_reg_timeout 60)
else()
  set(_reg_labels "fuzz;regression")
  set(_reg_timeout 30)
endif()
add_test(NAME fuzz.regressions
  COMMAND ${Python_EXECUTABLE} "${PROJECT_SOURCE_DIR}/test/fuzz/fuzz_cli.py" --bin $<TARGET_FILE:netcatch>
          --cases-file "${PROJECT_SOURCE_DIR}/test/fuzz/regressions.json" --jobs 2 --case-timeout ${_reg_timeout}
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
set_tests_properties(fuzz.regressions PROPERTIES LABELS "${_reg_labels}" TIMEOUT 600
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;${NETCATCH_LSAN_OPTIONS}")
# Issue 14: `netcatch shoot --aim` and the capture maps of `netcatch shoot map`.
netcatch_cli_tests(test_map_cli.py aim map_bad map_good warnings replay)
# Issue 14: OUTPUTS.md documents every column / key the commands write (test_outputs_doc.py).
netcatch_cli_tests(test_outputs_doc.py outputs_doc)
