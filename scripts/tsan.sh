#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The element tests under ThreadSanitizer (issue 15): gcc's -Db_sanitize=thread build in
# build-tsan (or $LOCOMOTION_TSAN_BUILD_DIR), the plugin and the gst-* tests only (default:
# gst-concurrency, eight and two whole chains in one process; name others as arguments, e.g.
# `scripts/tsan.sh gst-concurrency gst-faults`). GLib, GStreamer and OpenCV are not built with
# TSan and synchronise in ways it cannot see (futexes, TBB), so a preloaded shim tells TSan
# about GStreamer's GMutex/GRecMutex/GRWLock/GCond/g_once/GThreadPool calls
# (tests/sanitizers/tsan-glib-sync.c) and cv::parallel_for_'s fork and join
# (tsan-opencv-sync.cpp); what is left of the libraries' own noise is suppressed by
# tests/sanitizers/tsan.supp (each entry says why).
# Fails when a test fails or TSan reports a race. Not a step of .ci/run: it rests on the shims
# and suppressions above, fitted to the GLib, GStreamer, OpenCV and TBB of Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${LOCOMOTION_TSAN_BUILD_DIR:-build-tsan}"
tests=("$@")
[ ${#tests[@]} -gt 0 ] || tests=(gst-concurrency)
if [ ! -f "$build/build.ninja" ]; then
  meson setup "$build" -Db_sanitize=thread -Db_lundef=false >/dev/null || {
    echo "tsan: meson setup failed; see $build/meson-logs/meson-log.txt" >&2
    exit 1
  }
fi
# Only what the named tests need: the plugin, the tools they use and their executables.
targets=(gst/libgstlocomotion.so)
for t in "${tests[@]}"; do
  case $t in
    gst-*) targets+=("tests/gst/test-gst-${t#gst-}") ;;
    *) echo "tsan: $t is not an element test (gst-*)" >&2; exit 2 ;;
  esac
done
start=$SECONDS
ninja -C "$build" -j "${TSAN_BUILD_JOBS:-2}" "${targets[@]}" >"$build/compile.log" 2>&1 || {
  tail -n 40 "$build/compile.log" >&2
  echo "tsan: the build failed; the whole log is $build/compile.log" >&2
  exit 1
}
# The synchronisation TSan cannot see, told to it: GLib's locks, OpenCV's parallel loops.
shim="$build/tests/libtsan-sync.so"
cc -c -fPIC -O1 -o "$build/tests/tsan-glib-sync.o" tests/sanitizers/tsan-glib-sync.c \
  $(pkg-config --cflags glib-2.0)
c++ -c -fPIC -O1 -std=c++17 -o "$build/tests/tsan-opencv-sync.o" \
  tests/sanitizers/tsan-opencv-sync.cpp $(pkg-config --cflags opencv4)
c++ -shared -o "$shim" "$build/tests/tsan-glib-sync.o" "$build/tests/tsan-opencv-sync.o" \
  -lopencv_core -ldl
echo "tsan: the TSan build took $((SECONDS - start)) s"

supp="$PWD/tests/sanitizers"
# Every report, each with the other thread's stack; exit code 66 when there was one.
export TSAN_OPTIONS="suppressions=$supp/tsan.supp:history_size=4:second_deadlock_stack=1:exitcode=66:halt_on_error=0:report_signal_unsafe=0"
# gst-plugin-scanner is not built with TSan and cannot load the TSan plugin: scan in-process.
export GST_REGISTRY_FORK=no
# GLib's slice allocator hands blocks between threads through its own (unseen) locks: a buffer's
# metas, freed in one thread and reused in another, would race. With malloc, TSan sees reuse.
export G_SLICE=always-malloc
start=$SECONDS
status=0
meson test -C "$build" --no-rebuild --print-errorlogs --num-processes 1 --timeout-multiplier 6 \
  --logbase testlog-tsan --wrapper "env LD_PRELOAD=$PWD/$shim" "${tests[@]}" || status=$?
# (meson names the log after the wrapper too: testlog-tsan-env.txt)
log=$(ls -t "$build"/meson-logs/testlog-tsan*.txt | head -n 1)
races=$(grep -c '^WARNING: ThreadSanitizer' "$log" || true)
echo "tsan: ${tests[*]}: $races ThreadSanitizer reports (in $log) in $((SECONDS - start)) s"
grep -A 12 '^WARNING: ThreadSanitizer' "$log" | grep -E '^WARNING|^    #[0-3] ' | head -n 60 || true
[ "$races" -eq 0 ] || status=1
exit $status
