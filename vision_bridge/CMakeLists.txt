# vision_bridge: `sensing.model: vision` — the pursuit loop's BearingSensor on top of render's
# VisionPipeline. The only target that links both pursuit and render (render never sees pursuit);
# used by apps (the CLI) and bindings (the Python module), which call RegisterVisionSensor() at start.
add_library(netcatch_vision_bridge src/vision_sensor.cc)
add_library(netcatch::vision_bridge ALIAS netcatch_vision_bridge)
set_target_properties(netcatch_vision_bridge PROPERTIES EXPORT_NAME vision_bridge OUTPUT_NAME netcatch_vision_bridge)
target_include_directories(netcatch_vision_bridge PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(netcatch_vision_bridge
  PUBLIC netcatch_pursuit netcatch_render
  PRIVATE $<BUILD_INTERFACE:netcatch_warnings>)
install(TARGETS netcatch_vision_bridge EXPORT netcatchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
