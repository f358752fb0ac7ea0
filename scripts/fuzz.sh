#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# libFuzzer over every parser (tests/fuzz, issue 15): builds the fuzz targets with Debian's clang
# (libFuzzer + ASan + UBSan, undefined behaviour aborting) into build-fuzz (or
# $LOCOMOTION_FUZZ_BUILD_DIR), runs each target for FUZZ_SECONDS (default 60) from its seeds
# (tests/fuzz/corpus/TARGET, and the fixed crashers in tests/fuzz/regressions/TARGET), prints each
# target's executions and executions per second, and fails naming every crasher, timeout or
# leak found. Usage: scripts/fuzz.sh [TARGET...] (default: all six).
# A crasher found: fix the parser, then copy the file into tests/fuzz/regressions/TARGET/, where
# the normal test suite (fuzz-regressions) replays it.
set -euo pipefail
cd "$(dirname "$0")/.."

# Only this step needs clang and its sanitizer and libFuzzer runtimes.
packages=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

all=(bvh camera tsai model scene truth)
targets=("${@:-${all[@]}}")
for t in "${targets[@]}"; do
  [[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz: no target '$t' (known: ${all[*]})" >&2; exit 2; }
done
build="${LOCOMOTION_FUZZ_BUILD_DIR:-build-fuzz}"
seconds="${FUZZ_SECONDS:-60}"

if [ ! -f "$build/build.ninja" ]; then
  # Only the core library and the targets are built; the rest is configured, not compiled.
  CC=clang-14 CXX=clang++-14 meson setup "$build" -Dfuzzing=true \
    -Db_sanitize=address,undefined -Db_lundef=false -Dtests=disabled -Dexamples=disabled \
    -Dbench=disabled -Dintrospection=disabled >/dev/null || {
    echo "fuzz: meson setup failed; see $build/meson-logs/meson-log.txt" >&2
    exit 1
  }
fi
ninja -C "$build" -j "${FUZZ_BUILD_JOBS:-2}" "${targets[@]/#/tests/fuzz/fuzz-}" \
  >"$build/fuzz-compile.log" 2>&1 || {
  tail -n 40 "$build/fuzz-compile.log" >&2
  echo "fuzz: the build failed; the whole log is $build/fuzz-compile.log" >&2
  exit 1
}

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
failed=()
for t in "${targets[@]}"; do
  # The growing corpus stays in the build folder between runs; the seeds are read only.
  work="$build/fuzz-corpus/$t"
  artifacts="$build/fuzz-artifacts/$t"
  log="$build/fuzz-$t.log"
  rm -rf "$artifacts"
  mkdir -p "$work" "$artifacts"
  seeds=("tests/fuzz/corpus/$t")
  [ -d "tests/fuzz/regressions/$t" ] && seeds+=("tests/fuzz/regressions/$t")
  status=0
  "$build/tests/fuzz/fuzz-$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$work" "${seeds[@]}" >"$log" 2>&1 ||
    status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  found=$(find "$artifacts" -type f | sort)
  echo "fuzz: $t: ${runs:-?} runs in $seconds s (${rate:-?}/s), corpus $(find "$work" -type f | wc -l) inputs"
  if [ $status -ne 0 ] || [ -n "$found" ]; then
    grep -m 1 -E "ERROR: |runtime error: |==ERROR|ALARM|deadly signal|out-of-memory|uncaught" "$log" >&2 || tail -n 20 "$log" >&2
    echo "fuzz: $t failed (exit $status); log $log; found: ${found:-none}" >&2
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: crashers in ${failed[*]}: fix the parser, then add each file to tests/fuzz/regressions/TARGET/" >&2
  exit 1
fi
