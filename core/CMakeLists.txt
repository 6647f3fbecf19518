# core: config schema, RNG streams, run status, output writers, the CVODE wrapper.
# Knows nothing of nets or drones.
add_library(netcatch_core
  src/config.cc
  src/rng.cc
  src/skill.cc
  src/output.cc
  src/cvode_integrator.cc
  src/fast_nvector.cc
  src/mesh.cc
  src/scenarios.cc)
add_library(netcatch::core ALIAS netcatch_core)
netcatch_precompile(netcatch_core)
netcatch_unity(netcatch_core)
set_target_properties(netcatch_core PROPERTIES EXPORT_NAME core OUTPUT_NAME netcatch_core)
target_include_directories(netcatch_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(netcatch_core
  PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunlinsolklu SUNDIALS::sunlinsoldense
          SUNDIALS::sunlinsolspgmr SUNDIALS::sunmatrixsparse SUNDIALS::sunmatrixdense
          SUNDIALS::sunnonlinsolfixedpoint assimp::assimp ZLIB::ZLIB
  $<BUILD_INTERFACE:netcatch_warnings>)
# The data folder's paths are compiled into src/config.cc alone (DataDir()), not into the whole
# target: core's precompiled header then has no macro of ours, so netcatch_pursuit and
# netcatch_render reuse it instead of compiling two more (~8 s of CPU each per tree; a precompiled
# header built with a macro the user does not define is rejected, -Winvalid-pch). A source with
# its own definitions is compiled on its own in a unity build (CMake keeps it out of the batches).
set(_netcatch_core_data_defs NETCATCH_SOURCE_DATA_DIR="${NETCATCH_SOURCE_DATA_DIR}")
# A wheel (`pip install .`, SKBUILD) installs into a temporary prefix: nothing of it is compiled in
# (the package points NETCATCH_DATA_DIR at its netcatch/data, bindings/python/netcatch/__init__.py;
# a stable command line also lets ccache reuse the objects of a `cmake -B build` tree).
if(NOT SKBUILD)
  list(APPEND _netcatch_core_data_defs NETCATCH_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/netcatch")
endif()
set_source_files_properties(src/config.cc PROPERTIES COMPILE_DEFINITIONS "${_netcatch_core_data_defs}")
install(TARGETS netcatch_core EXPORT netcatchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
