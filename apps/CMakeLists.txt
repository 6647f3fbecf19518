# apps: the `netcatch` command-line program. CLI11 is confined to main.cc (it is slow to compile).
add_executable(netcatch main.cc net_command.cc calibrate_command.cc shoot_command.cc envelope_command.cc bench_net.cc bench_shoot.cc)
find_package(CLI11 REQUIRED)
target_link_libraries(netcatch PRIVATE netcatch_net CLI11::CLI11 netcatch_warnings)
# The pursuit loop: `netcatch run`, `netcatch batch`, `netcatch bench pursuit`.
target_sources(netcatch PRIVATE pursuit_command.cc)
target_link_libraries(netcatch PRIVATE netcatch_pursuit)
target_compile_definitions(netcatch PRIVATE NETCATCH_APPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
if(TARGET netcatch_render)
  target_sources(netcatch PRIVATE vision_command.cc bench_vision.cc)
  target_link_libraries(netcatch PRIVATE netcatch_render)
  target_compile_definitions(netcatch PRIVATE NETCATCH_HAS_RENDER=1)
  # sensing.model: vision (registered in main) and `netcatch bench vision-loop`.
  target_sources(netcatch PRIVATE bench_vision_loop.cc)
  target_link_libraries(netcatch PRIVATE netcatch_vision_bridge)
endif()
install(TARGETS netcatch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
netcatch_precompile(netcatch)
netcatch_unity(netcatch)

# The generator of the shipped vehicle meshes (data/meshes/*.obj): netcatch_make_meshes data/meshes
add_executable(netcatch_make_meshes make_meshes.cc)
target_link_libraries(netcatch_make_meshes PRIVATE netcatch_core netcatch_warnings)
