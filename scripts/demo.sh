#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Installs what is missing, builds, and runs the whole chain on the bundled default input,
# vtest.avi (PETS 2009 S2.L1 view 1, from Debian's opencv-doc), and on a generated
# walk → stand → run scene. Everything goes to one folder, out/ (or $LOCOMOTION_OUT): annotated
# MP4 videos, JSON Lines, BVH files and a PNG state timeline per scene.
# Usage: scripts/demo.sh [all|vtest|scene]: both parts (the default), or only one of them.
set -euo pipefail
cd "$(dirname "$0")/.."
part="${1:-all}"
case $part in all | vtest | scene) ;; *) echo "usage: $0 [all|vtest|scene]" >&2; exit 2 ;; esac
scripts/setup.sh
build="${LOCOMOTION_BUILD_DIR:-build}"
out="${LOCOMOTION_OUT:-out}"
mkdir -p "$out"
input=/usr/share/doc/opencv-doc/examples/data/vtest.avi
if [ "$part" != scene ] && [ ! -f "$input" ]; then
  echo "demo: $input is missing: install Debian's opencv-doc package" >&2
  exit 1
fi
export GST_PLUGIN_PATH="$PWD/$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
# The generated scene's people are the CMU clips shipped in data/mocap.
export LOCOMOTION_MOCAP_PATH="${LOCOMOTION_MOCAP_PATH:-$PWD/data/mocap}"

# The whole chain on one video: annotated MP4, JSON Lines (streaming and offline), one BVH per
# person, and the state timeline of the offline decoding as PNG.
run_chain() { # NAME VIDEO CAMERA HUMANTRACK_EXTRA
  local name=$1 video=$2 camera=$3 extra=$4 dir="$out/$1"
  mkdir -p "$dir"
  rm -f "$dir"/track-*.bvh
  gst-launch-1.0 -q filesrc location="$video" ! decodebin ! videoconvert ! bgsub \
    ! humantrack camera="$camera" $extra ! motionflow \
    ! locomotiondecode json-location="$dir/states.jsonl" \
        offline-json-location="$dir/states-offline.jsonl" smooth-phase=true \
        bvh-location="$dir/track-%u.bvh" \
    ! skeletonoverlay show-timeline=true view=top ! videoconvert \
    ! progressreport name="$name" update-freq=5 \
    ! x264enc speed-preset=veryfast ! mp4mux ! filesink location="$dir/annotated.mp4"
}

scene="$out/walk-stand-run"
dirs=()
if [ "$part" != scene ]; then
  echo "demo: 1/2 vtest.avi (PETS 2009 view 1, captured at 7 fps although its header says 10)"
  run_chain vtest "$input" examples/cameras/pets09-view001.yml "framerate=7/1"
  "$build/tools/locomotion-timeline" "$out/vtest/states-offline.jsonl" --longest 6 \
    -o "$out/vtest/timeline.png"
  dirs+=("$out/vtest")
fi

if [ "$part" != vtest ]; then
  echo "demo: 2/2 a generated walk -> stand -> run scene, with its ground truth"
  "$build/tools/locomotion-scene" render bench/tuning/transitions_tune.json -o "$scene" >/dev/null
  run_chain walk-stand-run "$scene/video.avi" "$scene/camera.yml" ""
  "$build/tools/locomotion-timeline" "$scene/states-offline.jsonl" --truth "$scene/truth.jsonl" \
    -o "$scene/timeline.png"
  "$build/bench/locomotion-decode-score" --header
  "$build/bench/locomotion-decode-score" "$scene/truth.jsonl" "$scene/states.jsonl" --fps 25 \
    --label "walk-stand-run, streaming"
  "$build/bench/locomotion-decode-score" "$scene/truth.jsonl" "$scene/states-offline.jsonl" \
    --fps 25 --label "walk-stand-run, offline + smooth phase"
  dirs+=("$scene")
fi

echo "demo: wrote"
for d in "${dirs[@]}"; do
  echo "  $d/annotated.mp4        boxes, ids, mode and phase, skeletons, timelines, top view"
  echo "  $d/states.jsonl         every frame's decisions as they streamed"
  echo "  $d/states-offline.jsonl whole-sequence decoding with the linear phase fit"
  echo "  $d/track-*.bvh          each person's recovered motion ($(ls "$d"/track-*.bvh 2>/dev/null | wc -l) files)"
  echo "  $d/timeline.png         state timeline (like the paper's Fig. 3)"
done
[ "$part" = vtest ] ||
  echo "  $scene/video.avi, truth.jsonl, camera.yml: the generated scene and its ground truth"
