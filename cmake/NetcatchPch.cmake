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
