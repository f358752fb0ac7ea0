#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (issue 15): gcc's
# -Db_sanitize=address,undefined build in build-asan (or $LOCOMOTION_ASAN_BUILD_DIR), every
# `meson test` test, leaks detected (LeakSanitizer at each process's exit) with only the
# libraries' own leaks suppressed (tests/sanitizers/lsan.supp, each entry says why), undefined
# behaviour fatal. Extra arguments go to meson test (e.g. a test's name). A step of .ci/run.
# Programs that are not ours but load our code (gst-launch-1.0, gst-inspect-1.0, python3 when
# it imports Gst) get the ASan runtime preloaded by the wrappers of tests/sanitizers/wrappers/,
# first on the tests' PATH; the shells, perl (GNU parallel) and other Python programs the tests
# run do not, so their own leaks at exit are not reported.
set -euo pipefail
cd "$(dirname "$0")/.."
# The Debian packages are scripts/setup.sh's (gcc's libasan8 and libubsan1 come with g++).
build="${LOCOMOTION_ASAN_BUILD_DIR:-build-asan}"
# -O1, as ASan's documentation advises: gcc compiles the UBSan-checked code at -O2 some 30 %
# slower (bvh.cpp: 320 s against 239 s on this shared machine) for no more findings.
if [ ! -f "$build/build.ninja" ]; then
  meson setup "$build" -Db_sanitize=address,undefined -Db_lundef=false -Doptimization=1 \
    >/dev/null || {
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
# Programs not built with ASan that load the plugin or the metas' library (gst-launch-1.0,
# gst-inspect-1.0, python3 importing Gst: the pipeline, docs, install, batch and example tests)
# need the ASan runtime first in their library list: the wrappers in tests/sanitizers/wrappers/
# preload it into just those processes (never into the shells, perl or the other Python
# programs around them, whose own leaks at exit are not ours), and build what a test compiles
# (cc: the install test's loco-print) with the sanitizers. The test executables are ASan-built.
libasan=$(gcc -print-file-name=libasan.so)
[ -f "$libasan" ] || { echo "sanitize: gcc has no libasan.so ($libasan); install libasan8" >&2; exit 1; }
export SANITIZE_LIBASAN="$libasan"
SANITIZE_LIBSTDCXX=$(g++ -print-file-name=libstdc++.so.6)
[ -f "$SANITIZE_LIBSTDCXX" ] || { echo "sanitize: g++ has no libstdc++.so.6" >&2; exit 1; }
export SANITIZE_LIBSTDCXX
# The interpreter the tests would choose for GStreamer from Python: the first python3 with gi.
SANITIZE_PYTHON3=
for p in python3 /usr/bin/python3; do
  if command -v "$p" > /dev/null && "$p" -c 'import gi' 2> /dev/null; then
    SANITIZE_PYTHON3=$(command -v "$p")
    break
  fi
done
export SANITIZE_PYTHON3="${SANITIZE_PYTHON3:-$(command -v python3)}"
export PATH="$supp/wrappers:$PATH"

start=$SECONDS
status=0
meson test -C "$build" --no-rebuild --print-errorlogs --num-processes "${SANITIZE_TEST_JOBS:-2}" \
  --timeout-multiplier 3 "$@" || status=$?
python3 scripts/test-summary.py "$build/meson-logs/testlog.junit.xml" || true
# LeakSanitizer's own stop-the-world tracer now and then crashes at a process's exit while other
# threads are still alive (google/sanitizers#1353: "Tracer caught signal 11", no leak report;
# seen once in example-loco-print-py's Python, not reproduced in 13 runs). When every failure
# is that crash, those tests run once more, leak detection on as before; any other failure
# stands.
if [ $status -ne 0 ]; then
  crashed=$(python3 - "$build/meson-logs/testlog.json" <<'PY'
import json
import sys
names = []
for line in open(sys.argv[1]):
    t = json.loads(line)
    if t["result"] in ("OK", "SKIP", "EXPECTEDFAIL"):
        continue
    out = (t.get("stdout") or "") + (t.get("stderr") or "")
    if "LeakSanitizer has encountered a fatal error" not in out or "ERROR: LeakSanitizer: detected" in out:
        sys.exit(0)
    names.append(t["name"].split(" / ")[-1])
print(" ".join(names))
PY
)
  if [ -n "$crashed" ]; then
    echo "sanitize: LeakSanitizer's tracer crashed at exit in $crashed, not a finding: once more"
    status=0
    # shellcheck disable=SC2086
    meson test -C "$build" --no-rebuild --print-errorlogs --num-processes "${SANITIZE_TEST_JOBS:-2}" \
      --timeout-multiplier 3 --logbase testlog-retry $crashed || status=$?
  fi
fi
echo "sanitize: the tests under ASan + UBSan took $((SECONDS - start)) s"
exit $status
