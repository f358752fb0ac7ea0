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
echo "demo: the chain so far is bgsub ! humantrack ! motionflow (locomotiondecode and"
echo "demo: skeletonoverlay come with the next steps)"

echo "demo: 1/3 the foreground mask of vtest.avi"
gst-launch-1.0 -q filesrc location="$input" ! decodebin ! videoconvert \
  ! bgsub show-mask=true ! videoconvert ! x264enc speed-preset=veryfast ! mp4mux \
  ! filesink location="$out/vtest-mask.mp4"

echo "demo: 2/3 tracking the pedestrians of vtest.avi (PETS 2009 view 1, captured at 7 fps)"
gst-launch-1.0 -q filesrc location="$input" ! decodebin ! videoconvert ! bgsub \
  ! humantrack camera=examples/cameras/pets09-view001.yml framerate=7/1 \
  ! motionflow show-flow=true ! videoconvert ! progressreport update-freq=10 \
  ! x264enc speed-preset=veryfast ! mp4mux ! filesink location="$out/vtest-flow.mp4"

echo "demo: 3/3 a generated walk -> stand -> run scene with its ground truth"
# The scene's people are driven by the motion capture in ../shared/mocap.
export LOCOMOTION_SHARED_DIR="${LOCOMOTION_SHARED_DIR:-$(cd .. && pwd)/shared}"
[ -d "$LOCOMOTION_SHARED_DIR/mocap" ] || {
  echo "demo: no motion capture at $LOCOMOTION_SHARED_DIR/mocap: set LOCOMOTION_SHARED_DIR" >&2; exit 1; }
"$build/tools/locomotion-scene" render tests/scenes/walk_stand_run.json -o "$out/walk-stand-run" >/dev/null
gst-launch-1.0 -q filesrc location="$out/walk-stand-run/video.avi" ! decodebin ! videoconvert \
  ! bgsub ! humantrack camera="$out/walk-stand-run/camera.yml" ! motionflow show-flow=true \
  ! videoconvert ! x264enc speed-preset=veryfast ! mp4mux \
  ! filesink location="$out/walk-stand-run/flow.mp4"

echo "demo: wrote"
echo "  $out/vtest-mask.mp4       foreground (people white, shadows grey)"
echo "  $out/vtest-flow.mp4       each tracked person's optical flow as arrows"
echo "  $out/walk-stand-run/      generated scene: video.avi, camera.yml, truth.jsonl, flow.mp4"
