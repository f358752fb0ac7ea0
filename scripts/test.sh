#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Installs what is missing, builds, and runs every test (unit, element and pipeline tests).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build="${LOCOMOTION_BUILD_DIR:-build}"
status=0
meson test -C "$build" --print-errorlogs --num-processes 2 "$@" || status=$?
# One closing line that counts the test cases (gtest cases, not executables).
python3 scripts/test-summary.py "$build/meson-logs/testlog.junit.xml" || true
exit $status
