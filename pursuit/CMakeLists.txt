# pursuit: the pursuit loop (sensing, cooperative estimation, comms; vehicles, control, formation,
# gimbal, fire decision). Depends on core (and on net only through the envelope/shot interface).
# Keep one source file per line so parallel additions merge cleanly.
add_library(netcatch_pursuit
  src/quadrotor.cc
  src/so3_controller.cc
  src/mpc.cc
  src/formation.cc
  src/gimbal.cc
  src/target_motion.cc
  src/modes.cc
  src/autofire.cc
  src/full_net_scorer.cc
  src/scenario.cc
  src/runner.cc
  src/trial_cost.cc
  src/sim.cc
  src/run_output.cc
  src/decision_log.cc
  src/sensing.cc
  src/comms.cc
  src/estimators.cc
  src/stream.cc
)
add_library(netcatch::pursuit ALIAS netcatch_pursuit)
netcatch_precompile_reuse(netcatch_pursuit netcatch_core)  # the same headers and flags (core/CMakeLists.txt)
netcatch_unity(netcatch_pursuit)
set_target_properties(netcatch_pursuit PROPERTIES EXPORT_NAME pursuit OUTPUT_NAME netcatch_pursuit)
target_include_directories(netcatch_pursuit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(netcatch_pursuit PUBLIC netcatch_core PRIVATE $<BUILD_INTERFACE:netcatch_warnings>)
# The fire decision uses the envelope model and the full-net shot of net/ (envelope.h, net_shot.h).
target_link_libraries(netcatch_pursuit PUBLIC netcatch_net)
install(TARGETS netcatch_pursuit EXPORT netcatchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
