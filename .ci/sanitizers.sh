#!/usr/bin/env bash
# Sanitizer CI job (cmake/Sanitizers.cmake, presets asan and tsan):
#
#   asan  the whole product (libraries, tools, every test suite) with AddressSanitizer +
#         LeakSanitizer + UndefinedBehaviorSanitizer (-fno-sanitize-recover=all) in build-asan,
#         then the full ctest suite: any report fails its test.
#   tsan  the suites that run threads, with ThreadSanitizer in build-tsan, then their tests
#         (TSAN_OPTIONS=halt_on_error=1). A suite runs threads when its test folder starts them
#         (std::thread, std::jthread, std::async, pthread_create) or when it tests the firmware
#         (pipeline worker and control threads, queues, LUT swaps) or host/ (replay threads,
#         progress reporting); the suites are read from tests/CMakeLists.txt.
#
# Usage: .ci/sanitizers.sh [asan] [tsan]     (default: both; JOBS=N for the build, default 2)
# Installs what it needs when missing (the project's packages from setup.sh's DEPS list; the
# sanitizer runtimes come with g++). Idempotent: re-running reuses the build directories.
# Suppressions: tsan only, .ci/tsan.supp (one entry: a lock-order report inside GDAL, which is not
# instrumented; the file gives the reason). A report in our code is fixed in the code.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
JOBS=${JOBS:-2}
PARTS=("$@")
[ ${#PARTS[@]} -eq 0 ] && PARTS=(asan tsan)

log() { printf '[sanitizers %(%H:%M:%S)T] %s\n' -1 "$*"; }

ensure_packages() {
  local DEPS=() deps=() missing=()
  # The project's dependency list, read from setup.sh without running it (it also builds).
  eval "$(sed -n '/^DEPS=(/,/)/p' setup.sh)"
  deps=("${DEPS[@]}" libasan8 libubsan1 libtsan2)
  for p in "${deps[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    log "installing ${missing[*]}"
    local sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

# Sanitizer run-time options, for the build too (gtest_discover_tests runs each test binary).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# print_suppressions=0: a matched suppression is not announced at exit, which would change the
# stderr of the `brdf` runs whose messages the tool tests compare.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$ROOT/.ci/tsan.supp:print_suppressions=0"

run_asan() {
  log "asan: configure build-asan"
  cmake --preset asan >/dev/null
  log "asan: build (all targets, -j$JOBS)"
  cmake --build build-asan -j "$JOBS"
  log "asan: ctest (the C++ suites)"
  local st=0
  ctest --test-dir build-asan --output-on-failure -j "$JOBS" -E '^python_tests$' || st=1
  # The listing is read whole before it is searched: `ctest -N | grep -q` under pipefail fails
  # whenever grep exits before ctest has written its last line (SIGPIPE), which skipped
  # python_tests without a word.
  local listing
  listing=$(ctest --test-dir build-asan -N -R '^python_tests$')
  if [[ "$listing" != *python_tests* ]]; then
    echo "sanitizers: python_tests is not in build-asan (the Python module was not configured:" \
         "see the cmake output of build-asan); the asan job runs the whole suite" >&2
    st=1
  else
    # The bindings' module is instrumented, the interpreter is not: the ASan run-time must be
    # loaded first (LD_PRELOAD), and CPython's deliberate at-exit leaks are not the module's
    # (leak checking stays on for every C++ suite above). libstdc++ is preloaded with it:
    # python3 does not link libstdc++, so when the run-time starts it cannot find the real
    # __cxa_throw for its interceptor, and the first C++ exception the module throws aborts the
    # process ("AddressSanitizer: CHECK failed: asan_interceptors.cpp:320
    # "((__interception::real___cxa_throw)) != (0)""). In the campaign tests that killed every
    # Dask worker that refused a bad line, and the campaign waited for workers until ctest's
    # 300 s timeout; with both preloaded the 31 tests pass in about 25 s.
    log "asan: ctest python_tests (ASan and libstdc++ preloaded into python3, leak checking off)"
    LD_PRELOAD="$(g++ -print-file-name=libasan.so):$(g++ -print-file-name=libstdc++.so.6)" \
      ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" \
      ctest --test-dir build-asan --output-on-failure -R '^python_tests$' || st=1
  fi
  return $st
}

# Test suites (target name) whose tests run threads; see the header.
threaded_suites() {
  local name folder
  while read -r name folder; do
    case "$folder" in
      firmware|firmware/*|host) echo "$name"; continue ;;
    esac
    if grep -rqE 'std::(thread|jthread|async)\b|pthread_create' "tests/$folder" --include='*.cpp' \
         --include='*.h' 2>/dev/null; then
      echo "$name"
    fi
  done < <(sed -nE 's/^[[:space:]]*brdf_test_suite\(([A-Za-z0-9_]+)[[:space:]]+([A-Za-z0-9_/]+).*/\1 \2/p' \
             tests/CMakeLists.txt)
}

run_tsan() {
  log "tsan: configure build-tsan"
  cmake --preset tsan >/dev/null
  local all targets=()
  all=$(cmake --build build-tsan --target help | sed -nE 's/^([A-Za-z0-9_-]+): .*/\1/p')
  # brdf-soak: the threaded pipeline run by the firmware_soak_short test (tests/CMakeLists.txt).
  for t in $(threaded_suites) brdf-soak; do
    grep -qx "$t" <<<"$all" && targets+=("$t")
  done
  if [ ${#targets[@]} -eq 0 ]; then
    echo "sanitizers: no threaded test suite found (tests/CMakeLists.txt)" >&2
    return 1
  fi
  log "tsan: build ${targets[*]} (-j$JOBS)"
  cmake --build build-tsan -j "$JOBS" --target "${targets[@]}"
  log "tsan: ctest (suites built above; the others are listed as *_NOT_BUILT and skipped)"
  # python_tests: the bindings' module is not among the threaded suites and is not built here.
  ctest --test-dir build-tsan --output-on-failure -j "$JOBS" -E '_NOT_BUILT$|^python_tests$'
}

ensure_packages
status=0
for part in "${PARTS[@]}"; do
  start=$SECONDS
  case "$part" in
    asan) run_asan || status=1 ;;
    tsan) run_tsan || status=1 ;;
    *) echo "sanitizers: unknown part '$part' (asan, tsan)" >&2; exit 2 ;;
  esac
  log "$part: $((SECONDS - start)) s"
done
exit $status
