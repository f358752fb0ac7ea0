#!/bin/sh
# The experiment that chose locomotiondecode's default sigma: the whole chain on the tuning
# scenes (bench/tuning/*.json, never the benchmark or test scenes) for each sigma given, one
# Markdown row per scene and sigma (locomotion-decode-score, default latency).
# Usage: bench/tune-decoder.sh [BUILD_DIR] [OUT_DIR] [SIGMA...]   (default sigmas: 0.15 0.3 0.5)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/tuning-scenes"}
if [ $# -gt 2 ]; then shift 2; else set -- 0.15 0.3 0.5; fi
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
score="$build/bench/locomotion-decode-score"
for tool in "$build/tools/locomotion-scene" "$score"; do
  [ -x "$tool" ] || { echo "tune-decoder.sh: $tool not found; build first" >&2; exit 2; }
done
"$score" --header
for scene in "$here"/tuning/*.json; do
  name=$(basename "$scene" .json)
  dir="$out/$name"
  [ -f "$dir/truth.jsonl" ] && [ "$dir/truth.jsonl" -nt "$scene" ] ||
    "$build/tools/locomotion-scene" render "$scene" -o "$dir" >/dev/null
  fps=$(sed -n 's/.*"fps"[[:space:]]*:[[:space:]]*\([0-9.][0-9.]*\).*/\1/p' "$scene" | head -n 1)
  for sigma in "$@"; do
    gst-launch-1.0 -q filesrc location="$dir/video.avi" ! decodebin ! videoconvert ! bgsub \
      ! humantrack camera="$dir/camera.yml" ! motionflow \
      ! locomotiondecode sigma="$sigma" json-location="$dir/decode-sigma-$sigma.jsonl" \
      ! fakesink >"$dir/decode-sigma-$sigma.log" 2>&1 ||
      { echo "tune-decoder.sh: the chain failed on $name; see $dir/decode-sigma-$sigma.log" >&2; exit 1; }
    "$score" "$dir/truth.jsonl" "$dir/decode-sigma-$sigma.jsonl" --fps "${fps:-25}" \
      --label "$name, sigma $sigma"
  done
done
