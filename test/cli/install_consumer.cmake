# cli.install_consumer (run with cmake -P): install the netcatch build tree into a temporary prefix,
# configure test/consumer against it with find_package(netcatch), build it and run the program.
#
#   -DNETCATCH_BUILD_DIR=<netcatch build tree>  -DCONSUMER_SOURCE_DIR=<test/consumer>
#   -DWORK_DIR=<scratch folder, wiped first>    -DGENERATOR=<CMake generator>
#   optional: -DMAKE_PROGRAM= -DCXX_COMPILER= -DBUILD_TYPE= -DCXX_FLAGS=
cmake_minimum_required(VERSION 3.25)
foreach(v NETCATCH_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "install_consumer.cmake: -D${v}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

function(step name)
  message(STATUS "[install_consumer] ${name}: ${ARGN}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "[install_consumer] ${name} failed (${rc}): ${ARGN}")
  endif()
endfunction()

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

step(install ${CMAKE_COMMAND} --install "${NETCATCH_BUILD_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/include/netcatch/net/net_shot.h")
  message(FATAL_ERROR "[install_consumer] the install tree lacks include/netcatch/net/net_shot.h")
endif()
file(GLOB_RECURSE package_config "${prefix}/*/netcatchConfig.cmake")
if(NOT package_config)
  message(FATAL_ERROR "[install_consumer] the install tree has no netcatchConfig.cmake")
endif()

set(configure_args -S "${CONSUMER_SOURCE_DIR}" -B "${build}" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(CXX_FLAGS)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}")
endif()
step(configure ${CMAKE_COMMAND} ${configure_args})
step(build ${CMAKE_COMMAND} --build "${build}")
step(run "${build}/netcatch_consumer")
message(STATUS "[install_consumer] OK")
