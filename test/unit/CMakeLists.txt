# C++ unit and validation tests (GoogleTest).
function(netcatch_gtest name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE netcatch_net GTest::gtest_main netcatch_warnings)
  include(GoogleTest)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

netcatch_gtest(core_test unit core_test.cc)
netcatch_gtest(jacobian_test unit jacobian_test.cc)
netcatch_gtest(net_physics_test unit net_physics_test.cc)
netcatch_gtest(alloc_test unit alloc_test.cc)
netcatch_gtest(integrators_test validation integrators_test.cc)
netcatch_gtest(mesh_test unit mesh_test.cc)
netcatch_gtest(contact_test unit contact_test.cc)
# mesh_test regenerates the shipped meshes with the generator and compares them byte for byte.
target_compile_definitions(mesh_test PRIVATE NETCATCH_MAKE_MESHES_EXE="$<TARGET_FILE:netcatch_make_meshes>")
add_dependencies(mesh_test netcatch_make_meshes)
netcatch_gtest(envelope_test unit envelope_test.cc)
netcatch_gtest(shoot_test unit shoot_test.cc)
netcatch_gtest(shoot_validation_test validation shoot_validation_test.cc)
# The pursuit loop (issue 4): vehicles, control, formation, safety, modes, scenario checks.
netcatch_gtest(pursuit_loop_test unit pursuit_loop_test.cc)
target_link_libraries(pursuit_loop_test PRIVATE netcatch_pursuit)
netcatch_gtest(pursuit_estimation_test unit pursuit_estimation_test.cc)
target_link_libraries(pursuit_estimation_test PRIVATE netcatch_pursuit)
# scorer: full_net (pursuit/full_net_scorer.h): the full net + contact verdict of a fired shot.
netcatch_gtest(full_net_scorer_test unit full_net_scorer_test.cc)
target_link_libraries(full_net_scorer_test PRIVATE netcatch_pursuit)
