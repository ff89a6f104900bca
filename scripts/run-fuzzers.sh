#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan + LSan) and runs each for a bounded time.
# Usage: scripts/run-fuzzers.sh [target...]   (default: every tests/fuzz/fuzz_*.cpp)
# Env: FUZZ_SECONDS (default 30) per target, VCALIB_FUZZ_BUILD_DIR (default build-fuzz).
# Fails on any crash, leak, timeout or sanitizer report; prints the executions per target.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${VCALIB_FUZZ_BUILD_DIR:-build-fuzz}
seconds=${FUZZ_SECONDS:-30}
shared=${VCALIB_SHARED_DATA:-$root/../shared/data}
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"

if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in tests/fuzz/fuzz_*.cpp; do
    n=$(basename "$f" .cpp)
    targets+=("${n#fuzz_}")
  done
fi

. scripts/compiler-cache.sh
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DVCALIB_FUZZ=ON -DVCALIB_BUILD_TESTS=ON "${cache_args[@]}" \
  -DVCALIB_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" >/dev/null
cmake --build "$build" -j"${VCALIB_FUZZ_JOBS:-2}" --target "${targets[@]/#/fuzz_}"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Seed corpus per target: opendbc and the hand-written DBCs for dbc, sample lines for candump,
# tests/fuzz/seeds/<name>/ when present.
seed() {
  local name=$1 dir=$work/corpus_$1
  mkdir -p "$dir"
  case $name in
    dbc)
      if [ -d "$shared/opendbc" ]; then
        find "$shared/opendbc" -name '*.dbc' | while read -r f; do
          cp "$f" "$dir/$(echo "${f#"$shared"/opendbc/}" | tr / _)"
        done
      fi
      cp tests/data/dbc/*.dbc "$dir/"
      ;;
    candump)
      printf '(1436509052.249713) vcan0 044#2A366C2BBA\n(1436509052.449847) vcan0 18FF0A10#\n' >"$dir/classic"
      printf '(1.500000) can0 123##5AAAAAAAAAAAAAAAAAAAAAAAA\n(2.000000) can0 7FF#R\n' >"$dir/fd_remote"
      printf '(3.000000) can0 20000040#0000000000000000\n\n(3.1) can0 123#1122334455667788_C T\n' >"$dir/error_dlc"
      ;;
  esac
  if [ -d "tests/fuzz/seeds/$name" ]; then cp -r "tests/fuzz/seeds/$name/." "$dir/"; fi
  echo "$dir"
}

status=0
summary=()
for t in "${targets[@]}"; do
  bin=$build/tests/fuzz/fuzz_$t
  corpus=$(seed "$t")
  log=$work/$t.log
  # Inputs up to 8 KB for the DBC parser: its opendbc seeds are up to 800 KB, and mutating whole
  # files under ASan gives few executions; every construct of the format fits in 8 KB.
  max_len=65536
  [ "$t" = dbc ] && max_len=8192
  echo "=== fuzz_$t: ${seconds} s, seeds: $(ls "$corpus" | wc -l)"
  set +e
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "$bin" "$corpus" -max_total_time="$seconds" -max_len="$max_len" -timeout=20 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$build/fuzz_${t}_" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  if [ $rc -ne 0 ] || grep -q -E 'runtime error:|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)' "$log"; then
    tail -n 60 "$log"
    echo "=== fuzz_$t: FAILED (exit $rc); reproducer: $build/fuzz_${t}_*"
    summary+=("fuzz_$t FAILED after ${execs:-?} executions")
    status=1
  else
    summary+=("fuzz_$t ok: ${execs:-?} executions in ${seconds} s")
  fi
done
echo
printf '%s\n' "${summary[@]}"
exit $status
