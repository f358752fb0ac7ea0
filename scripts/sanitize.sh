#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (issue 15): gcc's
# -Db_sanitize=address,undefined build in build-asan (or $LOCOMOTION_ASAN_BUILD_DIR), every
# `meson test` test, leaks detected (LeakSanitizer at each process's exit) with only the
# libraries' own leaks suppressed (tests/sanitizers/lsan.supp, each entry says why), undefined
# behaviour fatal. Extra arguments go to meson test (e.g. a test's name).
# Not yet a step of .ci/run: the whole suite has not been seen clean under it (see issue 15's
# note): the core tests, fuzz-regressions and gst-metas, gst-bgsub, gst-errors have.
set -euo pipefail
cd "$(dirname "$0")/.."
# The Debian packages are scripts/setup.sh's (gcc's libasan8 and libubsan1 come with g++).
build="${LOCOMOTION_ASAN_BUILD_DIR:-build-asan}"
if [ ! -f "$build/build.ninja" ]; then
  meson setup "$build" -Db_sanitize=address,undefined -Db_lundef=false >/dev/null || {
    echo "sanitize: meson setup failed; see $build/meson-logs/meson-log.txt" >&2
    exit 1
  }
fi
start=$SECONDS
meson compile -C "$build" -j "${SANITIZE_BUILD_JOBS:-2}" >"$build/compile.log" 2>&1 || {
  tail -n 40 "$build/compile.log" >&2
  echo "sanitize: the build failed; the whole log is $build/compile.log" >&2
  exit 1
}
echo "sanitize: the ASan + UBSan build took $((SECONDS - start)) s"

supp="$PWD/tests/sanitizers"
# Full stacks at each malloc: GLib and GStreamer have no frame pointers, so the fast unwinder
# stops inside them and suppressions by caller cannot match.
export ASAN_OPTIONS="detect_leaks=1:fast_unwind_on_malloc=0"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# GStreamer scans plugins in a helper (gst-plugin-scanner) that is not built with ASan and so
# cannot load the ASan plugin: scan in the test's own process instead.
export GST_REGISTRY_FORK=no
# Programs not built with ASan load the plugin and the metas' library too (gst-launch-1.0,
# gst-inspect-1.0 and python3 in the pipeline, docs, install, batch and example tests): the
# ASan runtime must come first in them, so every test runs with it preloaded. meson's own
# process does not (--wrapper applies to the tests only).
libasan=$(gcc -print-file-name=libasan.so)
[ -f "$libasan" ] || { echo "sanitize: gcc has no libasan.so ($libasan); install libasan8" >&2; exit 1; }

start=$SECONDS
status=0
meson test -C "$build" --no-rebuild --print-errorlogs --num-processes "${SANITIZE_TEST_JOBS:-2}" \
  --timeout-multiplier 3 --wrapper "env LD_PRELOAD=$libasan" "$@" || status=$?
python3 scripts/test-summary.py "$build/meson-logs/testlog.junit.xml" || true
echo "sanitize: the tests under ASan + UBSan took $((SECONDS - start)) s"
exit $status
