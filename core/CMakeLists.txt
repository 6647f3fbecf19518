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
target_compile_definitions(netcatch_core PRIVATE NETCATCH_SOURCE_DATA_DIR="${NETCATCH_SOURCE_DATA_DIR}")
# A wheel (`pip install .`, SKBUILD) installs into a temporary prefix: nothing of it is compiled in
# (the package points NETCATCH_DATA_DIR at its netcatch/data, bindings/python/netcatch/__init__.py;
# a stable command line also lets ccache reuse the objects of a `cmake -B build` tree).
if(NOT SKBUILD)
  target_compile_definitions(netcatch_core PRIVATE NETCATCH_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/netcatch")
endif()
install(TARGETS netcatch_core EXPORT netcatchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
