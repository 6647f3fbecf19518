#!/usr/bin/env bash
# netcatch bootstrap: from a fresh clone on Debian 12 to a built, tested netcatch.
#
#   bash apps/bootstrap.sh run    install what is missing, build, run one closed-loop capture trial (pursuit_default)
#   bash apps/bootstrap.sh test   install what is missing, build, run the whole ctest suite but the
#                                 unit label, then build a sanitizer tree (ASan + UBSan) and run the
#                                 unit tests there (each unit test runs once, under the sanitizers;
#                                 the long physics checks of the unit executables are label
#                                 validation and run in the release tree), then the long validation
#                                 sweeps (label long) when they fit CI's budget
#
# Phases: Debian packages (the install line of the project notes STACK.md; only the missing ones, apt
# is skipped entirely when all are present) -> Python packages (PIP_PACKAGES below, for the python3 on
# PATH, only the missing ones) -> configure (Ninja, Release, tests + python + bench; the unit tests
# only when the sanitizer tree is skipped; precompiled headers and unity builds of the libraries and
# the CLI in both trees: cmake/NetcatchPch.cmake) ->
# build -> run | test. Every phase is idempotent: re-running only redoes what is out of date.
#
# Environment (all optional):
#   NETCATCH_BUILD_DIR       build tree (default: build)
#   NETCATCH_ASAN_BUILD_DIR  sanitizer build tree of `test` (default: build-asan)
#   NETCATCH_OUT_DIR         output folder of `run` (default: out/net_default)
#   NETCATCH_JOBS            parallel build/test jobs (default: nproc)
#   NETCATCH_SKIP_ASAN=1     `test` without the sanitizer tree (the unit tests then run in the release tree)
#   NETCATCH_RELEASE_UNIT_TESTS=1  build and run the unit tests in the release tree too
#   NETCATCH_LONG=auto|1|0   the long validation sweeps (label long): when the phases before took at most
#                            NETCATCH_LONG_IF_BEFORE s (default 1400; auto, the default), always, never
#   NETCATCH_ASAN_LABELS     ctest labels of the sanitizer run (default 'unit|sanitize'; e.g. 'unit|regression|validation')
# `test` prints the wall and CPU time of every phase in its summary (the CI budget: <= 30 min on 2 cores).
# Relative paths are relative to the repository root.
set -euo pipefail

# The whole script is one { ... } block: bash parses it completely before running anything, so
# editing or updating this file (git pull) while it runs cannot change what the running copy does.
{
usage() {
  echo "usage: bash apps/bootstrap.sh run|test" >&2
  exit 2
}
[[ $# -eq 1 ]] || usage
MODE="$1"
[[ "$MODE" == run || "$MODE" == test ]] || usage
# The long sweeps' switch of `test` (section 4b), checked before any work is done.
LONG_MODE="${NETCATCH_LONG:-auto}"
LONG_IF_BEFORE="${NETCATCH_LONG_IF_BEFORE:-1400}"
[[ "$LONG_MODE" =~ ^(0|1|auto)$ ]] ||
  { echo "bootstrap: NETCATCH_LONG=$LONG_MODE: expected 0, 1 or auto" >&2; exit 2; }
[[ "$LONG_IF_BEFORE" =~ ^[0-9]+$ ]] ||
  { echo "bootstrap: NETCATCH_LONG_IF_BEFORE=$LONG_IF_BEFORE: expected whole seconds" >&2; exit 2; }

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"

BUILD_DIR="${NETCATCH_BUILD_DIR:-build}"
ASAN_DIR="${NETCATCH_ASAN_BUILD_DIR:-build-asan}"
OUT_DIR="${NETCATCH_OUT_DIR:-out/pursuit_default}"
JOBS="${NETCATCH_JOBS:-$(nproc 2>/dev/null || echo 2)}"

T0=$SECONDS
TIMES_FILE="$(mktemp "${TMPDIR:-/tmp}/netcatch-bootstrap-times.XXXXXX")"
trap 'rm -f "$TIMES_FILE"' EXIT
# CPU seconds used so far by this script and every process it waited for (bash's `times`: user + sys
# of the shell and of its reaped children, which include ninja's compilers and ctest's tests). On a
# shared machine the wall time says little; the CPU time is the budget figure to compare.
# Sets CPU_NOW (call it in this shell, never in $(...): a subshell has no reaped children).
cpu_now() {
  times >"$TIMES_FILE"
  CPU_NOW="$(awk '{ for (i = 1; i <= NF; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } }
       END { printf "%d", s }' "$TIMES_FILE")"
}
PHASE_LINES=()
phase_name=""
phase_start=$SECONDS
phase_cpu=0
phase() {
  phase_name="$*"
  phase_start=$SECONDS
  cpu_now
  phase_cpu=$CPU_NOW
  printf '\n==> [bootstrap %s] %s\n' "$MODE" "$*"
}
phase_done() {
  cpu_now
  local wall=$((SECONDS - phase_start)) cpu=$((CPU_NOW - phase_cpu))
  printf '    done in %ds (CPU %ds)\n' "$wall" "$cpu"
  PHASE_LINES+=("$(printf '%6ds wall %6ds CPU  %s' "$wall" "$cpu" "$phase_name")")
}
die() {
  printf '\nbootstrap: error: %s\n' "$*" >&2
  exit 1
}

# ------------------------------------------------------------------------------------------------
# 1. Debian packages: exactly the install line of STACK.md.
DEB_PACKAGES=(build-essential cmake ninja-build pkg-config git libeigen3-dev libsundials-dev
  libsuitesparse-dev libfcl-dev libccd-dev liboctomap-dev libbullet-dev libassimp-dev libopencv-dev
  libosmesa6-dev libgl-dev libegl-dev libopengl-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libyaml-cpp-dev)

phase "Debian packages (${#DEB_PACKAGES[@]} of the Debian 12 stack)"
command -v dpkg-query >/dev/null || die "dpkg-query not found: this script expects Debian 12 (bookworm)"
missing=()
for p in "${DEB_PACKAGES[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)"
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "    all ${#DEB_PACKAGES[@]} packages are installed: skipping apt-get"
else
  echo "    missing (${#missing[@]}): ${missing[*]}"
  SUDO=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || die "not root and no sudo: install as root: apt-get install -y ${missing[*]}"
    SUDO=(sudo)
  fi
  if [[ ${#missing[@]} -gt 4 ]]; then
    echo "    a large install (SUNDIALS pulls MPI/PETSc, OpenCV pulls Qt5/VTK): expect several minutes"
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update
  "${SUDO[@]}" apt-get install -y "${missing[@]}" </dev/null
fi
phase_done

# ------------------------------------------------------------------------------------------------
# 2. Python: the python3 on PATH (pyenv CPython 3.11 on the reference machine).
# pip package -> the module it provides (pyyaml is imported as yaml); pandas: netcatch.load_run & co.;
# dask[distributed] (imported as distributed), pyarrow, tqdm: netcatch.sweep (Dask, Parquet, progress);
# scikit-build-core: `pip install .` of the package (python.pip_install builds it without isolation).
PIP_PACKAGES=(numpy pybind11 pytest matplotlib pyyaml pandas "dask[distributed]" pyarrow tqdm scikit-build-core)
PIP_MODULES=(numpy pybind11 pytest matplotlib yaml pandas distributed pyarrow tqdm scikit_build_core)
phase "Python packages (${PIP_PACKAGES[*]})"
command -v python3 >/dev/null || die "python3 not found on PATH (need CPython >= 3.11)"
PYTHON="$(python3 -c 'import sys; print(sys.executable)')"
[[ -n "$PYTHON" && -x "$PYTHON" ]] || die "python3 does not report a usable sys.executable"
python3 -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)' ||
  die "$PYTHON is Python $(python3 -c 'import platform; print(platform.python_version())'); netcatch needs >= 3.11"
echo "    interpreter: $PYTHON ($(python3 -c 'import platform; print(platform.python_version())'))"
pip_missing=()
for i in "${!PIP_PACKAGES[@]}"; do
  python3 -c "import ${PIP_MODULES[$i]}" 2>/dev/null || pip_missing+=("${PIP_PACKAGES[$i]}")
done
if [[ ${#pip_missing[@]} -eq 0 ]]; then
  echo "    ${PIP_PACKAGES[*]} are importable: skipping pip"
else
  echo "    installing with pip: ${pip_missing[*]}"
  python3 -m pip install "${pip_missing[@]}" </dev/null ||
    die "pip install failed for $PYTHON (an externally-managed system python? use a pyenv/venv python3 on PATH)"
  python3 -c "import $(IFS=,; echo "${PIP_MODULES[*]}")" ||
    die "${PIP_PACKAGES[*]} still not importable after pip install"
fi
PYBIND11_DIR="$(python3 -m pybind11 --cmakedir)"
echo "    pybind11 CMake folder: $PYBIND11_DIR"
phase_done

# ------------------------------------------------------------------------------------------------
# 3. Configure and build.
# A tree configured with another generator cannot be reconfigured with Ninja: refuse, do not wipe.
check_generator() {
  local dir="$1" gen
  if [[ -f "$dir/CMakeCache.txt" ]]; then
    gen="$(sed -n 's/^CMAKE_GENERATOR:INTERNAL=//p' "$dir/CMakeCache.txt")"
    [[ -z "$gen" || "$gen" == Ninja ]] ||
      die "$dir was configured with the '$gen' generator; remove it (rm -rf $dir) or set NETCATCH_BUILD_DIR"
  fi
}

# The unit-label GoogleTest executables run once, in the sanitizer tree of `test` (ASan + UBSan):
# the release tree builds them only when that tree is skipped (NETCATCH_SKIP_ASAN=1), or when
# NETCATCH_RELEASE_UNIT_TESTS=1 asks for them (test/unit/CMakeLists.txt, NETCATCH_UNIT_TESTS).
RELEASE_UNIT=OFF
if [[ "${NETCATCH_SKIP_ASAN:-0}" == 1 || "${NETCATCH_RELEASE_UNIT_TESTS:-0}" == 1 ]]; then RELEASE_UNIT=ON; fi
phase "configure $BUILD_DIR (Ninja, Release, precompiled headers, unity builds, tests + python + bench; unit tests $RELEASE_UNIT)"
check_generator "$BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release \
  -DNETCATCH_BUILD_TESTS=ON -DNETCATCH_BUILD_PYTHON=ON -DNETCATCH_BUILD_BENCH=ON \
  -DNETCATCH_UNIT_TESTS="$RELEASE_UNIT" \
  -DNETCATCH_SANITIZE=OFF -DNETCATCH_PCH=ON -DNETCATCH_UNITY=ON \
  -DPython_EXECUTABLE="$PYTHON" -Dpybind11_DIR="$PYBIND11_DIR"
phase_done

phase "build $BUILD_DIR (-j$JOBS)"
cmake --build "$BUILD_DIR" -j"$JOBS"
phase_done

# ------------------------------------------------------------------------------------------------
# 4a. run: the main job on its default scenario: one closed-loop cooperative capture trial
# (data/scenarios/pursuit_default.yaml: 4 pursuers, STT estimation, MPC formation, auto-fire from
# the envelope table, every shot scored by the full net + contact).
if [[ "$MODE" == run ]]; then
  phase "run the default pursuit trial (data/scenarios/pursuit_default.yaml) -> $OUT_DIR"

  OUT_ABS="$(realpath -m "$OUT_DIR")"
  rc=0
  "$BUILD_DIR/apps/netcatch" run --out "$OUT_DIR" || rc=$?
  phase_done
  case $rc in
    0) echo
       echo "bootstrap run: complete in $((SECONDS - T0))s. Outputs in $OUT_ABS/:"
       echo "    config.resolved.yaml, seed.txt   the full scenario of the run and its seed (re-run it exactly)"
       echo "    summary.json                    status, shots, the full-net verdict, estimate errors"
       echo "    events.csv, *.csv, log.npz      vehicle states, commands, gimbal errors, estimates, raw estimator inputs"
       echo "    fig5.png                        3-D paths, gimbal error, estimate errors, capturable periods"
       echo "  a single net shot at a target: $BUILD_DIR/apps/netcatch shoot; the envelope: netcatch envelope validate" ;;
    3) echo
       echo "bootstrap run: the trial ended early (exit 3); partial outputs and the status are in $OUT_ABS/" ;;
    *) echo
       echo "bootstrap run: netcatch run failed (exit $rc)" >&2 ;;
  esac
  exit "$rc"
fi

# ------------------------------------------------------------------------------------------------
# 4b. test: the whole suite, then the sanitizer tree's unit tests (ASan + UBSan), then the long
# validation sweeps when they fit.
summary_of() {  # the summary line ctest printed into log $1
  grep -E '[0-9]+% tests passed' "$1" | tail -n 1 || echo "(no ctest summary line: see the log above)"
}
LOG_DIR="$(mktemp -d "${TMPDIR:-/tmp}/netcatch-bootstrap.XXXXXX")"
trap 'rm -rf "$LOG_DIR" "$TIMES_FILE"' EXIT

# Not here: label long (last phase), the by-hand labels packaging (python.pip_install: `pip install .`
# compiles the project again) and bench (python.bench_sweep: 1,000-trial timing runs), and the unit
# tests unless the release tree builds them (they run in the sanitizer tree below).
phase "ctest: the whole suite in $BUILD_DIR (-j$JOBS), except the labels long (last), packaging and bench (by hand)"
main_rc=0
ctest --test-dir "$BUILD_DIR" -LE '^(long|packaging|bench)$' --output-on-failure --no-tests=error -j"$JOBS" --timeout 900 2>&1 |
  tee "$LOG_DIR/main.log" || main_rc=$?
phase_done

# The sanitizer tree: ASan + UBSan at -O1 -g1 (line tables are enough for ASan's reports, and the
# tree compiles faster than at -O2 -g), no Python module, no benchmarks. Its tests, by default: label
# `unit` and label `sanitize`, the CLI and validation tests at reduced size (issue 13 D5: the
# bad-input tables of every command, a good shot, the golden, the usage checks, the config fuzzer at
# 200 cases, the cheap validation tests; test/cli/CMakeLists.txt NETCATCH_SANITIZE_CLI,
# test/unit/CMakeLists.txt SANITIZE). NETCATCH_ASAN_LABELS='unit|regression|validation' runs every
# CLI and validation test there (minus the entries that only time things or rebuild a CMake project,
# ASAN_EXCLUDE): ~1 h of CPU, beyond CI's budget (the full-net shots cost ~20x under ASan).
# Unity builds there too (2026-12-25, uncached, the three targets below at -j2: 845 s of CPU against
# 1,066 s without, load 3-5; cmake/NetcatchPch.cmake).
ASAN_LABELS="${NETCATCH_ASAN_LABELS:-unit|sanitize}"
ASAN_EXCLUDE='^(cli\.bench|cli\.vision_bench|cli\.vision_loop_bench|cli\.install_consumer)$'
asan_rc=0
asan_summary="skipped (NETCATCH_SKIP_ASAN=1)"
if [[ "${NETCATCH_SKIP_ASAN:-0}" != 1 ]]; then
  phase "configure $ASAN_DIR (ASan + UBSan, -O1 -g1, precompiled headers, unity builds, python and benchmarks off)"
  check_generator "$ASAN_DIR"
  cmake -S . -B "$ASAN_DIR" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DNETCATCH_SANITIZE=ON -DNETCATCH_PCH=ON -DNETCATCH_UNITY=ON \
    -DNETCATCH_BUILD_TESTS=ON -DNETCATCH_UNIT_TESTS=ON -DNETCATCH_BUILD_PYTHON=OFF -DNETCATCH_BUILD_BENCH=OFF \
    -DPython_EXECUTABLE="$PYTHON" || asan_rc=$?
  phase_done

  if [[ $asan_rc -eq 0 ]]; then
    # Labels of GoogleTest executables only (unit, validation): build just those (target
    # netcatch_gtests: no CLI, which is a fifth of the tree's compile time); any other label needs
    # the whole tree.
    # Label unit alone: target netcatch_unit_gtests (not the validation-only executables either);
    # with sanitize: those, the validation executables with sanitize tests and the CLI.
    ASAN_TARGET=()
    if [[ "$ASAN_LABELS" == unit ]]; then
      ASAN_TARGET=(--target netcatch_unit_gtests)
    elif [[ "$ASAN_LABELS" == 'unit|sanitize' || "$ASAN_LABELS" == 'sanitize|unit' ]]; then
      ASAN_TARGET=(--target netcatch_unit_gtests netcatch_sanitize_gtests netcatch)
    elif [[ "$ASAN_LABELS" =~ ^(unit|validation)(\|(unit|validation))*$ ]]; then
      ASAN_TARGET=(--target netcatch_gtests)
    fi
    phase "build $ASAN_DIR (-j$JOBS${ASAN_TARGET[*]:+, ${ASAN_TARGET[*]}})"
    cmake --build "$ASAN_DIR" -j"$JOBS" "${ASAN_TARGET[@]}" || asan_rc=$?
    phase_done
  fi

  if [[ $asan_rc -eq 0 ]]; then
    phase "ctest -L '$ASAN_LABELS' in $ASAN_DIR (ASan + UBSan; excluded: $ASAN_EXCLUDE)"
    export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:strict_string_checks=1}"
    export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
    # The config fuzzer (ConfigFuzz.*, 4,000 cases in the release tree) at 800 cases: ASan's
    # question is memory errors in the loader, not the rare input (~12x slower here).
    export NETCATCH_FUZZ_CASES="${NETCATCH_FUZZ_CASES:-800}"
    ctest --test-dir "$ASAN_DIR" -L "$ASAN_LABELS" -E "$ASAN_EXCLUDE" --output-on-failure \
      --no-tests=error -j"$JOBS" --timeout 1200 2>&1 | tee "$LOG_DIR/asan.log" || asan_rc=$?
    asan_summary="$(summary_of "$LOG_DIR/asan.log")"
    phase_done
  else
    asan_summary="not run: configuring or building $ASAN_DIR failed (exit $asan_rc, see above)"
  fi
fi

# The long validation sweeps (label long: the 500-target boundary draw of the envelope's skill)
# run last, and by default only when they fit CI's budget: NETCATCH_LONG=auto (the default) runs them
# when the phases before took at most NETCATCH_LONG_IF_BEFORE seconds of wall time (default 1400 =
# 23.3 min: 30 min less the long draw's ~330 s on 2 cores and a margin). On the default net in air
# (2026-12-25, fresh clone of b1bb2ce, load ~2) the draw took 326 s of wall, 618 s of CPU, after
# 1,474 s of phases before it; on the drag-free net it was ~415 s of CPU / ~210 s of wall and the
# gate 1560. NETCATCH_LONG=1 always, =0 never.
# They judge the envelope on more draws; every check that guards correctness runs above, always.
long_rc=0
long_summary="skipped (NETCATCH_LONG=0)"
run_long=0
if [[ "$LONG_MODE" == 1 ]]; then
  run_long=1
elif [[ "$LONG_MODE" == auto ]]; then
  if (( SECONDS - T0 <= LONG_IF_BEFORE )); then
    run_long=1
  else
    long_summary="skipped: the phases before took $((SECONDS - T0)) s > NETCATCH_LONG_IF_BEFORE=$LONG_IF_BEFORE s (CI's budget); run them with NETCATCH_LONG=1, or: ctest --test-dir $BUILD_DIR -L long"
    echo "==> [bootstrap test] ctest -L long: $long_summary"
  fi
fi
if [[ $run_long == 1 ]]; then
  phase "ctest -L long in $BUILD_DIR (the full validation draws)"
  ctest --test-dir "$BUILD_DIR" -L long --output-on-failure --no-tests=ignore -j"$JOBS" --timeout 1800 2>&1 |
    tee "$LOG_DIR/long.log" || long_rc=$?
  long_summary="$(summary_of "$LOG_DIR/long.log")"
  phase_done
  [[ $long_rc -ne 0 ]] && main_rc=$long_rc
fi

cpu_now
echo
echo "==> [bootstrap test] summary ($((SECONDS - T0))s wall, ${CPU_NOW}s CPU on $(nproc 2>/dev/null || echo '?') cores;" \
  "load now: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?'))"
for line in "${PHASE_LINES[@]}"; do echo "    $line"; done
echo "    long validation sweeps (ctest -L long): $long_summary"
main_line="    whole suite ($BUILD_DIR, ctest):"
asan_line="    sanitizer tests ($ASAN_DIR, ctest -L '$ASAN_LABELS'):"
if [[ $main_rc -ne 0 || $asan_rc -ne 0 ]]; then
  echo "bootstrap test: FAILED (whole suite: exit $main_rc, sanitizer tests: exit $asan_rc)" >&2
fi
# The last line is ctest's own summary line: the whole suite's, or the sanitizer run's when only
# that one failed.
if [[ $asan_rc -ne 0 && $main_rc -eq 0 ]]; then
  echo "$main_line $(summary_of "$LOG_DIR/main.log")"
  echo "$asan_line"
  echo "$asan_summary"
else
  echo "$asan_line $asan_summary"
  echo "$main_line"
  summary_of "$LOG_DIR/main.log"
fi
[[ $main_rc -eq 0 && $asan_rc -eq 0 ]] || exit 1
exit 0
}
