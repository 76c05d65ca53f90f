#!/usr/bin/env bash
# Fuzz CI job: builds the libFuzzer targets of tests/fuzz (clang, -fsanitize=fuzzer,address,
# undefined; cmake --preset fuzz) into build-fuzz and runs each for a bounded time on its seed
# corpus. Fails on any crash, sanitizer report, leak, timeout (-timeout per input), memory blow-up
# (-rss_limit_mb) or broken property (the feeds abort).
#
# Usage: .ci/fuzz.sh [TARGET...]            (default: every tests/fuzz/fuzz_*.cpp)
#   FUZZ_SECONDS=60   time per target (-max_total_time)
#   FUZZ_SEED=fixed   libFuzzer's -seed: "fixed" (the default, for CI) gives each target its own
#                     constant seed (seed_for below): every run on a fresh clone tries the same
#                     inputs in the same order (a faster machine only gets further along the same
#                     sequence), so a landing cannot turn red by the luck of a seed; a number N
#                     gives every target -seed=N; "random" lets libFuzzer pick (it prints the seed)
#                     for exploratory runs
#   FUZZ_PARALLEL=2   targets run at once (one core each)
#   JOBS=2            build parallelism
# A finding is left in build-fuzz/fuzz-artifacts/TARGET/ (crash-*, leak-*, timeout-*, oom-*);
# reproduce it with `build-fuzz/tests/fuzz/fuzz_TARGET FILE`, minimize it with
# `-minimize_crash=1 -runs=10000 FILE`, then add it to tests/fuzz/regressions/TARGET/ (the
# regression suite tests/fuzz_regressions runs it in the ordinary build).
# Inputs the fuzzer finds are kept in build-fuzz/fuzz-corpus/TARGET (it grows across runs); the
# seed corpus in tests/fuzz/corpus is only read. Idempotent; installs what it needs when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
FUZZ_PARALLEL=${FUZZ_PARALLEL:-2}
JOBS=${JOBS:-2}

log() { printf '[fuzz %(%H:%M:%S)T] %s\n' -1 "$*"; }

ensure_packages() {
  local DEPS=() missing=()
  # The project's dependency list, read from setup.sh without running it (it also builds), and
  # clang with its fuzzer/sanitizer runtimes and the symbolizer for readable reports.
  eval "$(sed -n '/^DEPS=(/,/)/p' setup.sh)"
  for p in "${DEPS[@]}" clang libclang-rt-14-dev llvm; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    log "installing ${missing[*]}"
    local sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

# Per target: the longest input (-max_len) and the dictionary.
max_len() {
  case "$1" in
    lut_file) echo 65536 ;;
    merl) echo 16384 ;;
    nav_record) echo 12288 ;;  # past LineAssembler's 4096-byte buffer
    *) echo 4096 ;;
  esac
}
dict_for() {
  case "$1" in
    model_toml|scene_toml|bake_scene|fit_spec) echo tests/fuzz/dict/toml.dict ;;
    csv|measurements_csv) echo tests/fuzz/dict/csv.dict ;;
    envi_header|envi_cube) echo tests/fuzz/dict/envi_header.dict ;;
    nk_yaml|nav_record|sensor_config) echo "tests/fuzz/dict/$1.dict" ;;
    line_nav) echo tests/fuzz/dict/nav_record.dict ;;
    *) echo "" ;;
  esac
}

# The fixed seed of a target: the CRC of its name (POSIX cksum), never 0 (libFuzzer's "pick one").
seed_for() {
  case "${FUZZ_SEED:-fixed}" in
    fixed) local c; c=$(printf '%s' "$1" | cksum | cut -d' ' -f1); echo $(( c % 2147483646 + 1 )) ;;
    random) echo 0 ;;
    *[!0-9]*|'') echo "fuzz: FUZZ_SEED must be fixed, random or a positive number" >&2; exit 2 ;;
    *) echo "$FUZZ_SEED" ;;
  esac
}
seed_for check >/dev/null

TARGETS=("$@")
if [ ${#TARGETS[@]} -eq 0 ]; then
  for f in tests/fuzz/fuzz_*.cpp; do
    t=$(basename "$f" .cpp)
    TARGETS+=("${t#fuzz_}")
  done
fi

ensure_packages
log "configure build-fuzz"
cmake --preset fuzz >/dev/null
# A target the fuzz build leaves out (tests/fuzz/CMakeLists.txt says why at configure time) is
# reported as skipped.
configured=$(cmake --build build-fuzz --target help | sed -nE 's/^(fuzz_[A-Za-z0-9_]+): .*/\1/p')
BUILD=() skipped=0
for t in "${TARGETS[@]}"; do
  if grep -qx "fuzz_$t" <<<"$configured"; then
    BUILD+=("$t")
  else
    echo "$t: skipped (not configured in build-fuzz: see the cmake warning of tests/fuzz)"
    skipped=$((skipped + 1))
  fi
done
TARGETS=("${BUILD[@]}")
log "build ${#TARGETS[@]} targets (-j$JOBS)"
cmake --build build-fuzz -j "$JOBS" --target "${TARGETS[@]/#/fuzz_}"

# Sanitizer options of the runs: every report is fatal, leaks included.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

run_target() {
  local t=$1
  local bin=build-fuzz/tests/fuzz/fuzz_$t seeds=tests/fuzz/corpus/$t
  local work=build-fuzz/fuzz-corpus/$t art=build-fuzz/fuzz-artifacts/$t
  local logf=build-fuzz/fuzz-logs/$t.log
  mkdir -p "$work" "$art" build-fuzz/fuzz-logs
  local args=(-max_total_time="$FUZZ_SECONDS" -rss_limit_mb=2048 -malloc_limit_mb=2048
              -timeout=10 -max_len="$(max_len "$t")" -print_final_stats=1 -seed="$(seed_for "$t")"
              -artifact_prefix="$art/")
  local d; d=$(dict_for "$t")
  [ -n "$d" ] && args+=(-dict="$d")
  if "$bin" "${args[@]}" "$work" "$seeds" >"$logf" 2>&1; then
    echo "$t: ok (seed $(grep -m1 -o 'Seed: [0-9]*' "$logf" | grep -o '[0-9]*$'), $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$logf" | grep -o '[0-9]*$') runs, corpus $(ls "$work" | wc -l))"
    return 0
  fi
  echo "$t: FAILED (seed $(grep -m1 -o 'Seed: [0-9]*' "$logf" | grep -o '[0-9]*$'); log $logf; artifacts in $art/)"
  grep -E 'ERROR:|SUMMARY:|runtime error:|fuzz property failed|deadly signal|Test unit written' "$logf" | head -20 | sed 's/^/    /'
  return 1
}

log "run each target for ${FUZZ_SECONDS} s, ${FUZZ_PARALLEL} at a time"
pass=0 fail=0
results=$(mktemp)
trap 'rm -f "$results"' EXIT
for t in "${TARGETS[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$FUZZ_PARALLEL" ]; do wait -n || true; done
  ( if run_target "$t"; then echo "pass $t" >>"$results"; else echo "fail $t" >>"$results"; fi ) &
done
wait
while read -r verdict t; do
  case "$verdict" in pass) pass=$((pass + 1)) ;; fail) fail=$((fail + 1)) ;; esac
done <"$results"
missing=$(( ${#TARGETS[@]} - pass - fail ))
[ "$missing" -gt 0 ] && fail=$((fail + missing))
echo "fuzz: $pass passed, $fail failed, $skipped skipped"
[ "$fail" -eq 0 ]
