# bindings: the Python package `netcatch` (issue 12): the pybind11 extension is its private submodule
# `netcatch._core` (target netcatch_python, file <build>/bindings/netcatch/_core.<abi>.so) and the
# pure-Python modules of bindings/python/netcatch/ (tables, plots) are copied beside it at build
# time, so that `PYTHONPATH=<build>/bindings python3 -c "import netcatch"` gives the whole package.
# (The extension used to be a top-level module named `netcatch`; a package and a module cannot share
# that name, so the extension became `netcatch._core` and the package re-exports all of it.)
# Depends on net (and core).
#
# STACK.md: find Python (the real interpreter, not a pyenv shim) BEFORE pybind11, and use PyPI's
# pybind11 3.x (Debian's 2.10 segfaults with numpy 2). pybind11_DIR may be passed in; if not, ask
# the interpreter where its pybind11 package keeps its CMake files.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR AND NOT pybind11_ROOT)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
    OUTPUT_VARIABLE _netcatch_pybind11_dir
    OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _netcatch_pybind11_rc
    ERROR_QUIET)
  if(_netcatch_pybind11_rc EQUAL 0 AND EXISTS "${_netcatch_pybind11_dir}")
    set(pybind11_DIR "${_netcatch_pybind11_dir}" CACHE PATH "pybind11 CMake package folder" FORCE)
  endif()
endif()
find_package(pybind11 3 CONFIG REQUIRED)

# pybind11's defaults are kept: LTO (-flto=auto) and stripping in Release. STACK.md records that the
# LTO link step can raise an Eigen -Wmaybe-uninitialized warning (the optimiser re-diagnoses
# third-party code after inlining across translation units). It is silenced on the link step only:
# every compile step of our sources still runs with -Wall -Wextra -Werror, so a real
# maybe-uninitialized in our code fails the build there. (With the current sources the link is
# clean; the bindings instantiate no Eigen code.)
pybind11_add_module(netcatch_python MODULE
  netcatch_py.cc
  net_shot_py.cc
  pursuit_py.cc
  estimator_py.cc
  envelope_py.cc
  shoot_py.cc
  py_config.cc)
target_link_options(netcatch_python PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
netcatch_precompile(netcatch_python <pybind11/pybind11.h> <pybind11/numpy.h>)
set(NETCATCH_PYTHON_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/netcatch")
set_target_properties(netcatch_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY "${NETCATCH_PYTHON_PACKAGE_DIR}"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(netcatch_python PRIVATE NETCATCH_VERSION="${PROJECT_VERSION}")
target_link_libraries(netcatch_python PRIVATE netcatch::net netcatch_warnings)
target_link_libraries(netcatch_python PRIVATE netcatch_pursuit)
# The vision functions (render_view, detect, Renderer) when render/ is built.
if(TARGET netcatch_render)
  target_sources(netcatch_python PRIVATE vision_py.cc)
  target_link_libraries(netcatch_python PRIVATE netcatch_render)
  target_compile_definitions(netcatch_python PRIVATE NETCATCH_HAS_RENDER=1)
  target_link_libraries(netcatch_python PRIVATE netcatch_vision_bridge)  # sensing.model: vision
endif()

# The pure-Python modules (and the type stub _core.pyi of the compiled core, regenerated with
# bindings/make_stubs.py when a binding changes; python.readme checks it), copied into the build
# tree's package folder (edit them in the source tree; `cmake --build` copies what changed).
file(GLOB _netcatch_py_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/python/netcatch/*.py"
     "${CMAKE_CURRENT_SOURCE_DIR}/python/netcatch/*.pyi" "${CMAKE_CURRENT_SOURCE_DIR}/python/netcatch/py.typed")
set(_netcatch_py_copies "")
foreach(_src ${_netcatch_py_sources})
  get_filename_component(_name "${_src}" NAME)
  add_custom_command(OUTPUT "${NETCATCH_PYTHON_PACKAGE_DIR}/${_name}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${_src}" "${NETCATCH_PYTHON_PACKAGE_DIR}/${_name}"
    DEPENDS "${_src}"
    COMMENT "netcatch package: ${_name}")
  list(APPEND _netcatch_py_copies "${NETCATCH_PYTHON_PACKAGE_DIR}/${_name}")
endforeach()
# Where `python -m netcatch` finds the CLI in this build tree (not installed: a wheel carries the
# program as netcatch/bin/netcatch).
if(TARGET netcatch)
  file(GENERATE OUTPUT "${NETCATCH_PYTHON_PACKAGE_DIR}/_build_paths.py"
    CONTENT "# Written by CMake (bindings/CMakeLists.txt) for this build tree only.\ncli = r\"$<TARGET_FILE:netcatch>\"\n")
endif()
add_custom_target(netcatch_python_package ALL DEPENDS ${_netcatch_py_copies})
add_dependencies(netcatch_python netcatch_python_package)

if(SKBUILD)
  # `pip install .` / `pip install -e .` (pyproject.toml, scikit-build-core): the prefix is the wheel's
  # site-packages and the wheel takes the `python` component only: the compiled core, the CLI and the
  # data folder here; the pure-Python modules, _core.pyi and py.typed come from bindings/python/netcatch
  # through pyproject's wheel.packages (so that an editable install imports them from the source tree).
  install(TARGETS netcatch_python LIBRARY DESTINATION netcatch COMPONENT python)
  if(TARGET netcatch)
    install(TARGETS netcatch RUNTIME DESTINATION netcatch/bin COMPONENT python)
  endif()
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/data/" DESTINATION netcatch/data COMPONENT python)
  return()
endif()

# Installed into <prefix>/lib/python3.X/site-packages unless told otherwise; an RPATH reaches the
# netcatch libraries in <prefix>/lib should they be built shared.
set(NETCATCH_PYTHON_INSTALL_DIR
  "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
  CACHE STRING "Install folder of the netcatch Python module (relative to the prefix, or absolute)")
if(IS_ABSOLUTE "${NETCATCH_PYTHON_INSTALL_DIR}")
  set(_netcatch_py_abs "${NETCATCH_PYTHON_INSTALL_DIR}/netcatch")
else()
  set(_netcatch_py_abs "${CMAKE_INSTALL_PREFIX}/${NETCATCH_PYTHON_INSTALL_DIR}/netcatch")
endif()
file(RELATIVE_PATH _netcatch_py_to_lib "${_netcatch_py_abs}" "${CMAKE_INSTALL_FULL_LIBDIR}")
set_target_properties(netcatch_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_netcatch_py_to_lib}")
install(TARGETS netcatch_python LIBRARY DESTINATION "${NETCATCH_PYTHON_INSTALL_DIR}/netcatch")
install(FILES ${_netcatch_py_sources} DESTINATION "${NETCATCH_PYTHON_INSTALL_DIR}/netcatch")
