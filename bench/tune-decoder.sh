#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The experiment that chose locomotiondecode's defaults (sigma, stand-template, speed-window,
# speed-weight): the whole chain on the tuning scenes (bench/tuning/*.json, never the benchmark
# or test scenes) and on the real development half of vtest.avi (frames 0-399, scored against
# ../shared/pets09's ground truth; frames 400-794 are never tuned on), once per scene, its flow
# fed through a tee to one locomotiondecode per configuration. Prints a Markdown row per scene
# and configuration (locomotion-decode-score; locomotion-real-score for vtest).
# Usage: bench/tune-decoder.sh [BUILD_DIR] [OUT_DIR] [CONFIG...]
#   CONFIG  locomotiondecode properties, quoted, e.g. "sigma=0.2 stand-template=false"
#           (default: sigma 0.15, 0.2, 0.3, 0.5 with the defaults otherwise, and the paper's
#           P(o | stand) = 1 with the tracker's speed at sigma 0.3)
# Environment: TUNE_FLOW, motionflow's properties (e.g. "search=coarse-to-fine"), for tuning the
# flow on the same scenes.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/tuning-scenes"}
if [ $# -gt 2 ]; then
  shift 2
else
  set -- "sigma=0.15" "sigma=0.2" "sigma=0.3" "sigma=0.5" "sigma=0.3 stand-template=false speed-window=0"
fi
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
: "${LOCOMOTION_MOCAP_PATH:=$source_dir/data/mocap}"
export LOCOMOTION_MOCAP_PATH
export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
score="$build/bench/locomotion-decode-score"
real_score="$build/bench/locomotion-real-score"
for tool in "$build/tools/locomotion-scene" "$score" "$real_score"; do
  [ -x "$tool" ] || { echo "tune-decoder.sh: $tool not found; build first" >&2; exit 2; }
done

# decode VIDEO CAMERA DIR HUMANTRACK_EXTRA: the chain once, a locomotiondecode per configuration
# writing DIR/decode-K.jsonl (K: the configuration's number).
decode() {
  video=$1 camera=$2 dir=$3 extra=$4
  branches="" k=0
  for config in "$@"; do
    k=$((k + 1))
    [ $k -gt 4 ] || continue
    n=$((k - 4))
    branches="$branches t. ! queue max-size-buffers=0 max-size-time=0 max-size-bytes=0 ! locomotiondecode $config json-location=$dir/decode-$n.jsonl ! fakesink"
  done
  # shellcheck disable=SC2086 # the branches are words of the pipeline
  gst-launch-1.0 -q filesrc location="$video" ! decodebin ! videoconvert ! bgsub \
    ! humantrack camera="$camera" $extra ! motionflow ${TUNE_FLOW:-} ! tee name=t $branches \
    >"$dir/decode.log" 2>&1 ||
    { echo "tune-decoder.sh: the chain failed on $video; see $dir/decode.log" >&2; exit 1; }
}

"$score" --header
for scene in "$here"/tuning/*.json; do
  name=$(basename "$scene" .json)
  dir="$out/$name"
  [ -f "$dir/truth.jsonl" ] && [ "$dir/truth.jsonl" -nt "$scene" ] ||
    "$build/tools/locomotion-scene" render "$scene" -o "$dir" >/dev/null
  fps=$(sed -n 's/.*"fps"[[:space:]]*:[[:space:]]*\([0-9.][0-9.]*\).*/\1/p' "$scene" | head -n 1)
  decode "$dir/video.avi" "$dir/camera.yml" "$dir" "" "$@"
  n=0
  for config in "$@"; do
    n=$((n + 1))
    "$score" "$dir/truth.jsonl" "$dir/decode-$n.jsonl" --fps "${fps:-25}" --label "$name, $config"
  done
done

truth="$LOCOMOTION_SHARED_DIR/pets09/S2L1-View_001-truth-frames-0-399.jsonl"
if [ ! -f "$truth" ]; then
  echo "tune-decoder.sh: $truth is not there (development data beside the checkout): vtest.avi" \
    "was not scored" >&2
  exit 0
fi
dir="$out/vtest"
mkdir -p "$dir"
decode /usr/share/doc/opencv-doc/examples/data/vtest.avi \
  "$source_dir/examples/cameras/pets09-view001.yml" "$dir" "framerate=7/1" "$@"
n=0
for config in "$@"; do
  n=$((n + 1))
  echo
  echo "vtest 0-399, $config"
  "$real_score" --name "vtest" --first 0 --last 399 "$truth" "$dir/decode-$n.jsonl" | head -n 3
done
