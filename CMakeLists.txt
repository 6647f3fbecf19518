# netcatch — headless simulator of cooperative drone-on-drone net capture.
#
# One library target per folder (core <- net <- apps, bindings); the link graph enforces the
# dependency direction of DESIGN.md. Third-party headers are SYSTEM; our own code builds with
# -Wall -Wextra -Werror.
cmake_minimum_required(VERSION 3.25)
project(netcatch VERSION 0.1.0 LANGUAGES C CXX)

option(NETCATCH_BUILD_TESTS "Build the ctest suite" ON)
option(NETCATCH_BUILD_PYTHON "Build the pybind11 module 'netcatch'" ON)
option(NETCATCH_BUILD_BENCH "Build the google-benchmark micro-benchmarks" ON)
option(NETCATCH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(NETCATCH_BUILD_RENDER "Build render/ (OSMesa/EGL renderer, OpenCV detector) and the vision commands" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/NetcatchDeps.cmake)
include(cmake/NetcatchPch.cmake)

# Flags for our own targets only (never for third-party code).
add_library(netcatch_warnings INTERFACE)
target_compile_options(netcatch_warnings INTERFACE -Wall -Wextra -Werror)
if(NETCATCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The data folder (scenarios, net parameter sets) is found at run time through this path unless
# NETCATCH_DATA_DIR is set in the environment.
set(NETCATCH_SOURCE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

add_subdirectory(core)
add_subdirectory(net)
add_subdirectory(pursuit)
if(NETCATCH_BUILD_RENDER)
  add_subdirectory(render)
endif()
# sensing.model: vision — the pursuit loop's bearing sensor on render's pipeline (links both).
if(NETCATCH_BUILD_RENDER)
  add_subdirectory(vision_bridge)
endif()
add_subdirectory(apps)
if(NETCATCH_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
if(NETCATCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(NETCATCH_BUILD_BENCH)
  add_subdirectory(test/bench)
endif()

# Package export: find_package(netcatch) gives netcatch::core and netcatch::net.
include(CMakePackageConfigHelpers)
install(EXPORT netcatchTargets NAMESPACE netcatch:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/netcatch)
configure_package_config_file(cmake/netcatchConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/netcatchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/netcatch)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/netcatchConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/netcatchConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/netcatchConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/netcatch)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/netcatch)
