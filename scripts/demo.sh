#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on the bundled default input:
# vtest.avi (PETS 2009 S2.L1 view 1, from Debian's opencv-doc), through as much of the chain
# as exists. Results go to out/ (or $LOCOMOTION_OUT).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build="${LOCOMOTION_BUILD_DIR:-build}"
out="${LOCOMOTION_OUT:-out}"
mkdir -p "$out"
input=/usr/share/doc/opencv-doc/examples/data/vtest.avi
[ -f "$input" ] || { echo "demo: $input is missing: install Debian's opencv-doc package" >&2; exit 1; }

export GST_PLUGIN_PATH="$PWD/$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
echo "demo: the chain so far is bgsub (humantrack, motionflow, locomotiondecode and"
echo "demo: skeletonoverlay come with the next steps); writing the foreground mask of vtest.avi"
gst-launch-1.0 -q filesrc location="$input" ! decodebin ! videoconvert \
  ! bgsub show-mask=true ! videoconvert ! progressreport update-freq=5 \
  ! x264enc speed-preset=veryfast ! mp4mux ! filesink location="$out/vtest-mask.mp4"
echo "demo: wrote $out/vtest-mask.mp4 (people white, their shadows grey)"
