# render: the gimbal camera's offscreen renderer (OSMesa or EGL surfaceless, GL 3.3 core), the
# classical OpenCV detector with the paper's global-local search, neighbour elimination and the
# box -> bearing conversion (paper section IV-A/B/C). Depends on core only.
#
# STACK.md: never link OpenGL::GL / -lGL into an OSMesa target (frames come back black). Nothing here
# links libGL or libOpenGL: GL entry points are fetched through OSMesaGetProcAddress or
# eglGetProcAddress (src/gl_api.h), so both backends live in one library.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
# (no imgcodecs: PNGs are written by core's WritePng; loading the codecs' dependency tree costs
# ~0.1 s of CPU at every start of the netcatch program.)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)

add_library(netcatch_render
  src/camera.cc
  src/scene.cc
  src/gl_renderer.cc
  src/osmesa_context.cc
  src/egl_context.cc
  src/detector.cc
  src/neighbours.cc
  src/vision_pipeline.cc
  src/vision_scenes.cc)
add_library(netcatch::render ALIAS netcatch_render)
netcatch_precompile_reuse(netcatch_render netcatch_core)  # the same headers and flags (core/CMakeLists.txt)
netcatch_unity(netcatch_render)
set_target_properties(netcatch_render PROPERTIES EXPORT_NAME render OUTPUT_NAME netcatch_render)
target_include_directories(netcatch_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OpenCV is PUBLIC: detector.h and the image helpers take cv::Mat.
# libOSMesa is not linked but loaded by src/osmesa_context.cc on the first OSMesa context (dlopen:
# as a link dependency it costs every process start ~20 ms of CPU, libLLVM-15 behind it): its
# headers only, and its run-time name (the SONAME, major version of the file pkg-config links)
# with the file itself as the fallback.
list(GET OSMESA_LINK_LIBRARIES 0 _osmesa_file)
file(REAL_PATH "${_osmesa_file}" _osmesa_real)
get_filename_component(_osmesa_real_name "${_osmesa_real}" NAME)
if(NOT _osmesa_real_name MATCHES "^(lib[^.]+\\.so\\.[0-9]+)")
  message(FATAL_ERROR "render: cannot tell libOSMesa's run-time name from ${_osmesa_real} (${_osmesa_file})")
endif()
# (The target's precompiled header is core's, built without these two: GCC accepts a header whose
# text never names a macro the user defines; -Winvalid-pch would stop the build otherwise.)
target_compile_definitions(netcatch_render PRIVATE
  NETCATCH_OSMESA_SONAME="${CMAKE_MATCH_1}" NETCATCH_OSMESA_FILE="${_osmesa_file}")
target_include_directories(netcatch_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIRS})
target_link_libraries(netcatch_render
  PUBLIC netcatch_core ${OpenCV_LIBS}
  PRIVATE PkgConfig::EGL ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:netcatch_warnings>)
target_include_directories(netcatch_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
install(TARGETS netcatch_render EXPORT netcatchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
