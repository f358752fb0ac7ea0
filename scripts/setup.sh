#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Installs what gst-locomotion needs from Debian 12 packages, only what is missing, then
# configures and builds into build/ (or $LOCOMOTION_BUILD_DIR). Quiet when all is there.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  meson ninja-build pkg-config g++ python3
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
  gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  gstreamer1.0-plugins-ugly gstreamer1.0-libav
  libopencv-dev libeigen3-dev nlohmann-json3-dev libgtest-dev
  # vtest.avi, the real default input (PETS 2009 S2.L1 view 1).
  opencv-doc
  # Introspection of the metas for Python (examples/loco_print.py).
  gobject-introspection libgirepository1.0-dev python3-gi python3-gst-1.0
  # scripts/batch.sh: many videos in parallel.
  parallel
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build="${LOCOMOTION_BUILD_DIR:-build}"
if [ ! -f "$build/build.ninja" ]; then
  meson setup "$build" >/dev/null || { echo "setup: meson setup failed; see $build/meson-logs/meson-log.txt" >&2; exit 1; }
fi
# Two cores on the project's machines: build with both, no more.
meson compile -C "$build" -j 2 >"$build/compile.log" 2>&1 || {
  tail -n 40 "$build/compile.log" >&2
  echo "setup: the build failed; the whole log is $build/compile.log" >&2
  exit 1
}
