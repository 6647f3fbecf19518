# net: the full Kelvin-Voigt net (model, right-hand side, sparse Jacobian, launch), its integrators
# (CVODE through core, fixed-step explicit, Bullet soft-body peer) and the shot runner.
# Depends on core only.
add_library(netcatch_net
  src/net_model.cc
  src/net_dynamics.cc
  src/fixed_step.cc
  src/split_damping.cc
  src/net_shot.cc
  src/opening.cc
  src/calibrate.cc
  src/bullet_net.cc
  src/envelope.cc
  src/aim.cc
  src/shoot_map.cc
  src/warnings.cc
  src/contact.cc
  src/contact_oscillator.cc
  src/mass_split.cc
  src/mesh_sdf.cc
  src/capture.cc
  src/shoot.cc
  src/envelope_table.cc
  src/envelope_validation.cc
  src/shot_cost.cc)
add_library(netcatch::net ALIAS netcatch_net)
netcatch_precompile(netcatch_net)
netcatch_unity(netcatch_net)
set_target_properties(netcatch_net PROPERTIES EXPORT_NAME net OUTPUT_NAME netcatch_net)
target_include_directories(netcatch_net PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(netcatch_net PUBLIC netcatch_core PRIVATE $<BUILD_INTERFACE:netcatch_warnings>)
# The grid kernel vectorises only when sqrt need not set errno and comparisons may be if-converted
# (no trapping FP exceptions). Neither flag changes a single result: no reassociation, no FMA.
target_compile_options(netcatch_net PRIVATE -fno-math-errno -fno-trapping-math)
# Bullet (double precision) is PRIVATE: its BT_USE_DOUBLE_PRECISION define and headers never reach
# consumers of netcatch::net (no public header includes Bullet). Its headers are SYSTEM.
target_link_libraries(netcatch_net PRIVATE PkgConfig::BULLET)
# FCL (net-target contact) is PRIVATE too: only src/contact.cc includes it.
target_link_libraries(netcatch_net PRIVATE fcl)
install(TARGETS netcatch_net EXPORT netcatchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
