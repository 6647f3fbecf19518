# C++ unit and validation tests (GoogleTest).
#
# NETCATCH_UNIT_TESTS=OFF keeps the label-`unit` executables as targets (EXCLUDE_FROM_ALL: built only
# when named) but neither builds them by default nor registers them with ctest. `bootstrap.sh test`
# configures its release tree so: the unit label runs once, in the sanitizer tree (ASan + UBSan,
# -O1), instead of twice (a third of the release tree's compile). The validation, regression and
# python labels, which run on the release tree, do not depend on them.
option(NETCATCH_UNIT_TESTS "Build and register the label-unit GoogleTest executables" ON)
include(GoogleTest)
# netcatch_gtest(name label sources... [WHOLE] [ENVIRONMENT env...] [VALIDATION gtest-filter]
#                [SANITIZE gtest-filter] [SHARED_FIELD gtest-filter])
# Each GoogleTest is its own ctest (a process of its own), except with WHOLE: one ctest runs the
# whole executable, for suites whose tests share an expensive SetUpTestSuite (a net simulated once
# instead of once per test: a minute of the sanitizer run for envelope_test).
# VALIDATION: the tests of a `unit` executable that match the GoogleTest filter (A.x:B.y) are
# registered with label `validation` instead: they run in the release tree (which then builds the
# executable), not in the sanitizer tree. For the long physics checks (full-net shots through an
# impact, scheme against scheme): at ASan + UBSan -O1 they run ~20x slower than in release (a
# centred capture 125 s CPU against 6.4 s) while the sanitizers see the same code on the short
# shots left in `unit` (Shoot.FreeTargetConservesMomentum, Contact.*, Allocation.*).
# SANITIZE (label-validation executables): the validation tests cheap enough to run under the
# sanitizers too (issue 13 D5). In the sanitizer tree (NETCATCH_SANITIZE) one more ctest,
# <name>.sanitize, label `sanitize`, runs them (--gtest_filter); `bootstrap.sh test` runs
# `ctest -L 'unit|sanitize'` there (not the label validation). Their executables are the target
# netcatch_sanitize_gtests. (One ctest, not one per test: gtest_discover_tests of CMake 3.25 cannot
# give a test two labels.)
# SHARED_FIELD (label-unit tests): the unit tests that match the filter run as one ctest,
# <name>.shared_field (label unit), in one process: each builds the same target-mesh signed distance
# field (the sdf narrow phase, net/mesh_sdf.h), which MeshSdf::Shared caches for the process only;
# under ASan + UBSan that build is ~28 s of CPU (2 s in release), most of such a test's cost. The
# others stay one ctest each.
# The test programs share one precompiled header (cmake/NetcatchPch.cmake): its holder is compiled
# with exactly the flags netcatch_gtest gives a test program (-fPIE, -O0 in the sanitizer tree).
if(NETCATCH_PCH)
  add_executable(netcatch_gtest_pch EXCLUDE_FROM_ALL gtest_pch_stub.cc)
  target_link_libraries(netcatch_gtest_pch PRIVATE netcatch_net GTest::gtest netcatch_warnings)
  if(NETCATCH_SANITIZE)
    target_compile_options(netcatch_gtest_pch PRIVATE -O0)
  endif()
  netcatch_precompile(netcatch_gtest_pch <gtest/gtest.h>)
endif()
set(_netcatch_unit_gtest_targets "")
set(_netcatch_sanitize_gtest_targets "")
function(netcatch_gtest name label)
  cmake_parse_arguments(PARSE_ARGV 2 G "WHOLE" "VALIDATION;SANITIZE;SHARED_FIELD" "ENVIRONMENT")
  if(G_SHARED_FIELD AND (NOT label STREQUAL "unit" OR G_WHOLE))
    message(FATAL_ERROR "netcatch_gtest(${name}): SHARED_FIELD is for label-unit executables without WHOLE")
  endif()
  # The unit tests registered one by one: all but the validation and shared-field ones.
  set(_unit_filter "")
  if(G_VALIDATION AND label STREQUAL "unit")
    set(_unit_filter "${G_VALIDATION}")
  endif()
  if(G_SHARED_FIELD)
    if(_unit_filter)
      set(_unit_filter "${_unit_filter}:${G_SHARED_FIELD}")
    else()
      set(_unit_filter "${G_SHARED_FIELD}")
    endif()
  endif()
  if(G_SANITIZE AND NOT label STREQUAL "validation")
    message(FATAL_ERROR "netcatch_gtest(${name}): SANITIZE is for label-validation executables")
  endif()
  set(_units ${NETCATCH_UNIT_TESTS})
  if(NOT label STREQUAL "unit")
    set(_units TRUE)
  endif()
  set(_validation FALSE)
  if(G_VALIDATION AND label STREQUAL "unit")
    set(_validation TRUE)
  endif()
  if(NOT _units AND NOT _validation)
    add_executable(${name} EXCLUDE_FROM_ALL ${G_UNPARSED_ARGUMENTS})
  else()
    add_executable(${name} ${G_UNPARSED_ARGUMENTS})
  endif()
  target_link_libraries(${name} PRIVATE netcatch_net GTest::gtest_main netcatch_warnings)
  # In the sanitizer tree the test programs themselves compile at -O0 (the libraries they call keep
  # the tree's -O1): the test files are ~70 % of that tree's compile time and -O0 compiles them in
  # ~60 % of the time (pursuit_loop_test.cc: 30 s against 51 s CPU), while their run time is the
  # libraries'. Still instrumented: ASan and UBSan see the test code too.
  if(NETCATCH_SANITIZE)
    target_compile_options(${name} PRIVATE -O0)
  endif()
  netcatch_precompile_reuse(${name} netcatch_gtest_pch)
  if(label STREQUAL "unit")
    set(_netcatch_unit_gtest_targets ${_netcatch_unit_gtest_targets} ${name} PARENT_SCOPE)
  endif()
  if(G_SANITIZE)
    set(_netcatch_sanitize_gtest_targets ${_netcatch_sanitize_gtest_targets} ${name} PARENT_SCOPE)
  endif()
  set(_env "")
  if(G_ENVIRONMENT)
    set(_env ENVIRONMENT "${G_ENVIRONMENT}")
  endif()
  if(G_WHOLE)
    if(_units)
      add_test(NAME ${name} COMMAND ${name})
      set_tests_properties(${name} PROPERTIES LABELS ${label})
      if(G_ENVIRONMENT)
        set_tests_properties(${name} PROPERTIES ENVIRONMENT "${G_ENVIRONMENT}")
      endif()
    endif()
  else()
    if(_validation)
      gtest_discover_tests(${name} TEST_FILTER "${G_VALIDATION}" PROPERTIES LABELS validation ${_env} DISCOVERY_TIMEOUT 60)
    endif()
    if(_units AND _unit_filter)
      gtest_discover_tests(${name} TEST_FILTER "-${_unit_filter}" PROPERTIES LABELS ${label} ${_env} DISCOVERY_TIMEOUT 60)
    elseif(_units)
      gtest_discover_tests(${name} PROPERTIES LABELS ${label} ${_env} DISCOVERY_TIMEOUT 60)
    endif()
    if(_units AND G_SHARED_FIELD)
      add_test(NAME ${name}.shared_field COMMAND ${name} --gtest_filter=${G_SHARED_FIELD})
      # Every name of the filter must run: a renamed test would otherwise leave both registrations
      # silently (GoogleTest 1.12 passes a filter that selects nothing). "Running N tests" with any
      # other N fails the ctest (N < 10 names).
      string(REPLACE ":" ";" _names "${G_SHARED_FIELD}")
      list(LENGTH _names _n)
      if(_n GREATER 9)
        message(FATAL_ERROR "netcatch_gtest(${name}): at most 9 names in SHARED_FIELD")
      endif()
      set(_other "")
      foreach(_d RANGE 0 9)
        if(NOT _d EQUAL _n)
          string(APPEND _other "${_d}|")
        endif()
      endforeach()
      set_tests_properties(${name}.shared_field PROPERTIES LABELS ${label} TIMEOUT 1200
        FAIL_REGULAR_EXPRESSION "Running (${_other}[1-9][0-9]+) tests? from")
      if(G_ENVIRONMENT)
        set_tests_properties(${name}.shared_field PROPERTIES ENVIRONMENT "${G_ENVIRONMENT}")
      endif()
    endif()
  endif()
  if(G_SANITIZE AND NETCATCH_SANITIZE)
    add_test(NAME ${name}.sanitize COMMAND ${name} --gtest_filter=${G_SANITIZE})
    set_tests_properties(${name}.sanitize PROPERTIES LABELS sanitize TIMEOUT 1200)
    if(G_ENVIRONMENT)
      set_tests_properties(${name}.sanitize PROPERTIES ENVIRONMENT "${G_ENVIRONMENT}")
    endif()
  endif()
endfunction()

netcatch_gtest(core_test unit core_test.cc)
netcatch_gtest(skill_test unit skill_test.cc)
netcatch_gtest(jacobian_test unit jacobian_test.cc)
netcatch_gtest(net_physics_test unit net_physics_test.cc)
netcatch_gtest(split_damping_test unit split_damping_test.cc)
# Issue 9: opening metrics (net/opening.h).
netcatch_gtest(opening_test unit opening_test.cc)
# Issue 9: launch models (launch.model, net_model.h LaunchState).
netcatch_gtest(launch_test unit launch_test.cc)
# Issue 9 D5: `net calibrate` (net/calibrate.h): measurement checks, model figures, the written file;
# the recovery of known parameters (30-80 full shots per fit) runs on the Release tree.
netcatch_gtest(calibrate_test unit calibrate_test.cc)
netcatch_gtest(calibrate_validation_test validation calibrate_validation_test.cc)
netcatch_gtest(alloc_test unit alloc_test.cc)
# Issue 13: core/src/fast_nvector.cc kernels against stock SUNDIALS on the same shots.
netcatch_gtest(fast_kernels_test unit fast_kernels_test.cc)
target_include_directories(fast_kernels_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)  # fast_nvector.h
target_link_libraries(fast_kernels_test PRIVATE SUNDIALS::nvecserial)
# Issue 13 D5: the scheme-against-scheme agreement and the rtol convergence also under the sanitizers.
netcatch_gtest(integrators_test validation integrators_test.cc SANITIZE "Convergence.*:AllMethods/Agreement.*")
netcatch_gtest(mesh_test unit mesh_test.cc)
# The two Mavic sdf tests share their field (SHARED_FIELD above): ASan 24.1 -> 15.7 s of CPU.
netcatch_gtest(contact_test unit contact_test.cc
  SHARED_FIELD "Contact.SdfMatchesExactOnDrapedNet:Contact.SdfSkipOfUntouchedThreadsSeesContactsInTime")
# Issue 11: the normal contact over a step in closed form (contact_oscillator.h) against RK4.
netcatch_gtest(contact_oscillator_test unit contact_oscillator_test.cc)
# Issue 11: the target mesh's signed distance field against FCL, the winding number and thin parts.
netcatch_gtest(mesh_sdf_test unit mesh_sdf_test.cc WHOLE)  # one Mavic field for all its tests
target_link_libraries(mesh_sdf_test PRIVATE fcl)
# mesh_test regenerates the shipped meshes with the generator and compares them byte for byte.
target_compile_definitions(mesh_test PRIVATE NETCATCH_MAKE_MESHES_EXE="$<TARGET_FILE:netcatch_make_meshes>")
add_dependencies(mesh_test netcatch_make_meshes)
netcatch_gtest(envelope_test unit envelope_test.cc WHOLE)
# The full-net shots through an impact: release tree (label validation), see VALIDATION above.
# The unit tests of the sdf narrow phase share their field (SHARED_FIELD above): ASan 64.9 -> 35.7 s of CPU.
# Shoot.StiffenedSkinConservesMomentum (6 momentum shots, 46 s under ASan on stop 29's slow fresh clone)
# too: the memory paths it takes run under the sanitizers in Shoot.AnalyticSteppingConservesMomentum
# (analytic stepping, sdf, the skin on), Shoot.SplitDampingMissIsTheFreeFlightAndConservesMomentum
# (substep and analytic, sdf) and Allocation.SdfContactAllocatesNothing (the skin's force beyond
# stiff_depth, Compute and ComputeSubset).
netcatch_gtest(shoot_test unit shoot_test.cc VALIDATION
  "Shoot.CentredHitIsCaptured:Shoot.EdgeOrCornerThreadHitIsNotCaptured:Shoot.SdfNarrowPhaseAgreesWithExact:Shoot.TabulatedPathReplacesTheParabola:Shoot.MultirateMatchesRk4ThroughAnImpact:Shoot.MultirateVerdictsMatchSubsteps:Shoot.MissStopsEarlyWithTheSameVerdict:Shoot.CouplingConverges:Shoot.AnalyticPenetrationStaysInTheSkinOnFastShots:Shoot.StiffenedSkinKeepsTheTruthsPiercingDrawsInTheSkin:Shoot.StiffenedSkinConservesMomentum:Shoot.SkinOffIsTheFormerLawBitForBit:Shoot.SkinSubstepsKeepTheAirNetsPiercedDrawsInTheSkin:Shoot.SkinSubstepsConserveMomentumAndRepeat"
  SHARED_FIELD "Shoot.AnalyticSteppingConservesMomentum:Shoot.SplitDampingMissIsTheFreeFlightAndConservesMomentum")
netcatch_gtest(shoot_validation_test validation shoot_validation_test.cc)
# The pursuit loop (issue 4): vehicles, control, formation, safety, modes, scenario checks.
netcatch_gtest(pursuit_loop_test unit pursuit_loop_test.cc)
target_link_libraries(pursuit_loop_test PRIVATE netcatch_pursuit)
netcatch_gtest(pursuit_sim_test unit pursuit_sim_test.cc)
target_link_libraries(pursuit_sim_test PRIVATE netcatch_pursuit)
# Issue 10: the loop's decision-state log and its reader.
netcatch_gtest(decision_log_test unit decision_log_test.cc)
target_link_libraries(decision_log_test PRIVATE netcatch_pursuit)
netcatch_gtest(pursuit_estimation_test unit pursuit_estimation_test.cc)
target_link_libraries(pursuit_estimation_test PRIVATE netcatch_pursuit)
netcatch_gtest(envelope_table_test unit envelope_table_test.cc VALIDATION
  "EnvelopeTable.BuildsAreByteReproducibleAndShippedTableIsCurrent")
# The decisions' corner sums in SSE2 lanes (what a CPU without AVX runs) against the reference too.
if(NETCATCH_UNIT_TESTS)
  add_test(NAME EnvelopeTable.RimCrossingIsTheReferenceToRounding.sse2
           COMMAND envelope_table_test --gtest_filter=EnvelopeTable.RimCrossingIsTheReferenceToRounding)
  set_tests_properties(EnvelopeTable.RimCrossingIsTheReferenceToRounding.sse2 PROPERTIES LABELS unit
                       ENVIRONMENT NETCATCH_NO_AVX=1)
endif()
# Issue 12: the build and validation in the pieces the Dask engine runs (BuildNode / Assemble,
# PrepareValidation / ShootValidationDraw / ScoreValidation), in the sanitizer tree.
netcatch_gtest(envelope_pieces_test unit envelope_pieces_test.cc)
# Issue 13 D5: the validation's draws, crossings, twins and summary also under the sanitizers (not
# the skill check's 200 draws of full-net shots, nor SameSeedSameDraw's: ~20x slower there).
netcatch_gtest(envelope_validation_test validation envelope_validation_test.cc SANITIZE
  "EnvelopeValidation.BoundaryDraw*:EnvelopeValidation.CrossingAfterOpen*:EnvelopeValidation.Distributions*:EnvelopeValidation.UnknownDistribution*:EnvelopeValidation.TwinShot*:EnvelopeValidation.SummaryCarries*")
# The skill check on a larger boundary draw (label long: 500 targets, seed 3; bootstrap's `test` runs it last when the
# phases before fit CI's budget). Measured on the drag-free net, then the default (2026-12-24, main 139934e, contact 20000,
# capture fraction 0.5): 414 s of CPU,
# ~210 s of wall on 2 cores; tof recall 0.84 [0.79, 0.88], MCC 0.67 [0.61, 0.73] against the floors 0.4 / 0.3. It was
# 1,000 targets (~1,000 s of CPU, ~510 s of wall): CI never reached it (issue 13); 500 keep the intervals within +-0.05
# of recall and +-0.07 of MCC, 5x the power of the 100-draw validation test (seed 2).
# On the default net in air (2026-12-25, fresh clones of b1bb2ce and d36ac7b: the same figures): 566-618 s of CPU,
# 297-326 s of wall; tof recall 0.949 [0.920, 0.968], MCC 0.793 [0.738, 0.849] (its truth costs ~2.8x the CPU per box
# draw of the drag-free net's: a miss is no longer ended early).
add_test(NAME envelope_validation_full COMMAND envelope_validation_test --gtest_filter=*TofHasSkill*)
set_tests_properties(envelope_validation_full PROPERTIES LABELS long ENVIRONMENT NETCATCH_VALIDATION_DRAWS=500 TIMEOUT 1800)
# render/: the renderer (both backends), detector, neighbour elimination, bearing pipeline.
# Golden image: test/unit/golden/render_fixed_160x120.png (regenerate: NETCATCH_REGEN_GOLDEN=1).
if(TARGET netcatch_render)
  netcatch_gtest(render_test unit render_test.cc
    ENVIRONMENT "${NETCATCH_LSAN_OPTIONS}")
  # OpenCV's PNG codec reads the golden image and checks core's WritePng (the library itself has no
  # imgcodecs).
  find_package(OpenCV 4.6 REQUIRED COMPONENTS imgcodecs)
  target_link_libraries(render_test PRIVATE netcatch_render opencv_imgcodecs)
  target_compile_definitions(render_test PRIVATE NETCATCH_TEST_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
endif()
# Issue 13: the YAML loader + every command's config schema under a deterministic mutation fuzzer
# (the fuzz target lives in test/fuzz/, shared with the libFuzzer build).
if(TARGET netcatch_render)
  netcatch_gtest(config_fuzz_test unit config_fuzz_test.cc ../fuzz/config_fuzz_target.cc)
  target_link_libraries(config_fuzz_test PRIVATE netcatch_pursuit netcatch_render)
endif()
# scorer: full_net (pursuit/full_net_scorer.h): the full net + contact verdict of a fired shot.
netcatch_gtest(full_net_scorer_test unit full_net_scorer_test.cc VALIDATION "FullNetScorer.CentredHitIsCaptured")
target_link_libraries(full_net_scorer_test PRIVATE netcatch_pursuit)
# sensing.model: vision (vision_bridge/): the vision bearing sensor of the pursuit loop.
if(TARGET netcatch_vision_bridge)
  netcatch_gtest(vision_sensor_test unit vision_sensor_test.cc
    ENVIRONMENT "${NETCATCH_LSAN_OPTIONS}")
  target_link_libraries(vision_sensor_test PRIVATE netcatch_vision_bridge)
endif()

# `netcatch_gtests`: every GoogleTest executable of this folder (labels unit and validation) and
# what they run (netcatch_make_meshes), without the CLI, the Python module or the benchmarks. The
# sanitizer tree of `bootstrap.sh test` builds only this when its labels need no CLI.
get_property(_netcatch_gtest_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
add_custom_target(netcatch_gtests DEPENDS ${_netcatch_gtest_targets})
# `netcatch_unit_gtests`: only the executables with label-unit tests (the sanitizer tree builds them
# with netcatch_sanitize_gtests and the CLI for its default labels unit|sanitize), not the
# validation-only ones (integrators, shoot / envelope / calibrate validation).
add_custom_target(netcatch_unit_gtests DEPENDS ${_netcatch_unit_gtest_targets})
# `netcatch_sanitize_gtests`: the validation executables with label-sanitize tests (SANITIZE above).
add_custom_target(netcatch_sanitize_gtests DEPENDS ${_netcatch_sanitize_gtest_targets})
# Issue 11: mass splitting of the contacts that share a node (mass_split.h) through the closed form.
netcatch_gtest(mass_split_test unit mass_split_test.cc)
