# Precompiled headers (NETCATCH_PCH, default OFF; `bootstrap.sh` turns them on in its release and
# sanitizer trees): for the cold build CI pays on every clean clone.
#
# Measured (2026-12-24, -fsyntax-only of the headers alone): nlohmann/json.hpp 2.5 s of CPU,
# Eigen/Geometry 1.9 s, gtest 1.9 s, yaml-cpp 1.1 s, the standard headers ~1 s together; a
# translation unit of ours spends 3-5 s of CPU in them before a line of our code compiles.
# Compiled one after the other on the same machine (2026-12-24, load ~5), with / without:
#   release flags (-O3), 8 sources of core / net / pursuit / apps: 41.6 / 59.0 s of CPU (-30 %);
#   sanitizer tree (-O1, tests -O0, ASan + UBSan), 5 sources + 4 test programs: 122.6 / 140.9 s
#   (-13 %; the instrumentation is the larger part there), i.e. ~2 s per source file. Each
#   precompiled header costs ~10 s of CPU to build (six in the sanitizer tree), so the sanitizer
#   tree's ~130 sources save ~200 s of CPU, ~100 s of CI's wall time at -j2.
#
# Both of `bootstrap.sh`'s trees use them (a developer's tree does not, unless asked). With GCC 12,
# code of the standard library inlined from a precompiled header loses its system-header status for
# the optimiser's warnings, so -Warray-bounds (active from -O2 on) can report libstdc++'s known
# false positive in std::string; it did in one place (core/src/skill.cc, a push_back of a temporary
# string, now an emplace_back), and -Werror stops such a build, so it cannot pass unseen.
#
# Only third-party and standard headers are precompiled, never ours: a change to a netcatch header
# rebuilds exactly what it rebuilt before. The headers are force-included ahead of each source file
# of a target; none of our files defines a macro that configures them (no EIGEN_* / JSON_* define
# before their include), so the code compiled is the same (checked: net/src/aim.cc and opening.cc
# at -O3 disassemble identically with and without).
#
# netcatch_precompile(target [headers...]): the target's own precompiled header (libraries and
#   programs with several sources), plus the extra headers given.
# netcatch_precompile_reuse(target from): the one-source test programs reuse `from`'s precompiled
#   header (one of their own would cost more than it saves); `from` must be compiled with the same
#   flags (optimisation level, -fPIE), which test/unit/CMakeLists.txt's holder guarantees.
option(NETCATCH_PCH "Precompile the standard and third-party headers of our targets (cold-build time)" OFF)
set(NETCATCH_PCH_HEADERS
  <algorithm> <array> <chrono> <cmath> <cstdint> <cstdio> <filesystem> <fstream> <functional>
  <map> <memory> <optional> <random> <sstream> <stdexcept> <string> <vector>
  <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <yaml-cpp/yaml.h>)

# GCC silently parses the headers again when a precompiled header does not match the flags of a
# source file; -Winvalid-pch (an error under our -Werror) makes such a mismatch fail the build.
function(netcatch_require_valid_pch target)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Winvalid-pch)
  endif()
endfunction()

function(netcatch_precompile target)
  if(NETCATCH_PCH)
    target_precompile_headers(${target} PRIVATE ${NETCATCH_PCH_HEADERS} ${ARGN})
    netcatch_require_valid_pch(${target})
  endif()
endfunction()

function(netcatch_precompile_reuse target from)
  if(NETCATCH_PCH)
    target_precompile_headers(${target} REUSE_FROM ${from})
    netcatch_require_valid_pch(${target})
  endif()
endfunction()

# Unity builds (NETCATCH_UNITY, default OFF; `bootstrap.sh` turns them on in its release and
# sanitizer trees): the sources of each library and of the CLI are
# compiled NETCATCH_UNITY_BATCH at a time as one translation unit (CMake's UNITY_BUILD), so the
# templates they share (Eigen expressions, the net shot's types, std containers, nlohmann/yaml-cpp)
# are instantiated, optimised and emitted once per batch instead of once per file.
# Measured (2026-12-25, uncached release tree, whole `cmake --build` at -j2, user + sys CPU): 472 s
# with (load 3-5) against 617 s without (load 4-7), the same sources. The sanitizer tree (ASan +
# UBSan, -O1 -g1, bootstrap's configure line and its three targets netcatch_unit_gtests
# netcatch_sanitize_gtests netcatch, uncached, -j2, 2026-12-25): 845 s of CPU with against 1,066 s
# without (-21 %; load 3-5 both). netcatch_net's first batch of 8 sources alone had shown no gain
# there (87.9 s one by one against 87.4 s as one unit, -j1, load 4-8). In both builds two jobs ran
# nearly all the time (.ninja_log): the fewer, larger units add no serial tail at -j2. The tests of
# that tree pass with it (ctest -L 'unit|sanitize').
# Not the Python module (its binding files reuse helper names across files with other overloads, an
# error in one unit) nor the one-source test programs (nothing to share).
# What it does not change: the code. Each file's anonymous-namespace names must be unique within its
# batch (a clash is a redefinition error, not a silent change; net/src/calibrate.cc's kNaN was
# renamed for it); -std=c++20 (no GNU mode) compiles floating point without contraction, so
# inlining across the files of a batch cannot change a result. GCC's -Wsubobject-linkage is off in
# these targets: it reports a class of ours with a member of a file-local type when the file is not
# the main file, which in a unity build none is (net/src/contact.cc's NetTargetContact::Impl);
# the non-unity builds keep it.
option(NETCATCH_UNITY "Unity builds of the libraries and the CLI (cold-build time)" OFF)
set(NETCATCH_UNITY_BATCH 8 CACHE STRING "Sources per unity translation unit (NETCATCH_UNITY)")
function(netcatch_unity target)
  if(NETCATCH_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${NETCATCH_UNITY_BATCH})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
    endif()
  endif()
endfunction()
