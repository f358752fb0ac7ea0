#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Leave one subject out: does the default model hold for people it was not built from? For each
# CMU subject with walks or runs in data/mocap/cmu (the folder, however many it holds; not the
# stylised 131 takes), a model is built from every other subject's clips, and a scene of that
# subject (walk or run, stand, walk or run; 640x480, 25 fps) is decoded by the whole chain twice
# through a tee: with the model that holds the subject (the default's recipe) and with the one
# that does not. Prints a Markdown row per subject and model (locomotion-decode-score): the
# held-out rows should score within 5 points of the rows with the subject in the model.
# Usage: bench/loso-bench.sh [BUILD_DIR] [OUT_DIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-loso"}
export LOCOMOTION_MOCAP_PATH="$source_dir/data/mocap"
export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
cmu="$source_dir/data/mocap/cmu"
model_tool="$build/tools/locomotion-model"
scene_tool="$build/tools/locomotion-scene"
score="$build/bench/locomotion-decode-score"
for tool in "$model_tool" "$scene_tool" "$score"; do
  [ -x "$tool" ] || { echo "loso-bench.sh: $tool not found; build first (ninja -C $build)" >&2; exit 2; }
done
mkdir -p "$out"

# clips MODE [EXCLUDED_SUBJECT]: the walk or run clips of the folder, less one subject's.
clips() {
  for f in "$cmu"/*_"$1".bvh; do
    s=$(basename "$f" | cut -d_ -f1)
    [ "$s" = "${2:-}" ] || echo "$f"
  done
}
subjects=$( (ls "$cmu"/*_walk.bvh "$cmu"/*_run.bvh) | xargs -n1 basename | cut -d_ -f1 | sort -u)

# shellcheck disable=SC2046 # one argument per clip
"$model_tool" build --walk $(clips walk) --run $(clips run) --stand "$cmu/standing_idle.bvh" \
  -o "$out/model-all.json" >/dev/null
"$score" --header
for s in $subjects; do
  dir="$out/subject-$s"
  mkdir -p "$dir"
  # shellcheck disable=SC2046
  "$model_tool" build --walk $(clips walk "$s") --run $(clips run "$s") \
    --stand "$cmu/standing_idle.bvh" -o "$dir/model-without.json" >/dev/null
  walk=$(ls "$cmu/${s}"_*_walk.bvh 2>/dev/null | head -n 1 || true)
  run=$(ls "$cmu/${s}"_*_run.bvh 2>/dev/null | head -n 1 || true)
  first=${walk:-$run} second=${run:-$walk}
  mode1=walk mode2=run
  [ -n "$walk" ] || mode1=run
  [ -n "$run" ] || mode2=walk
  cat >"$dir/scene.json" <<SCENE
{
  "comment": "CMU subject $s: $mode1, stand, $mode2 (leave-one-subject-out bench).",
  "camera": {"focal_length_px": 600, "camera_height_m": 4.0, "tilt_deg": 20},
  "resolution": [640, 480], "fps": 25, "duration": 12, "seed": 1$s,
  "degradations": {"noise_sigma": 2.5, "jpeg_quality": 85},
  "people": [
    {"id": 1, "height": 1.74, "start": [-5.0, 9.0], "heading_deg": 8,
     "segments": [{"mode": "$mode1", "duration": 5, "clip": "$first"},
                  {"mode": "stand", "duration": 2},
                  {"mode": "$mode2", "duration": 5, "clip": "$second", "heading_deg": 172}]}
  ]
}
SCENE
  "$scene_tool" render "$dir/scene.json" -o "$dir" >/dev/null
  gst-launch-1.0 -q filesrc location="$dir/video.avi" ! decodebin ! videoconvert ! bgsub \
    ! humantrack camera="$dir/camera.yml" ! motionflow ! tee name=t \
    t. ! queue ! locomotiondecode model="$out/model-all.json" json-location="$dir/with.jsonl" ! fakesink \
    t. ! queue ! locomotiondecode model="$dir/model-without.json" json-location="$dir/without.jsonl" \
    ! fakesink >"$dir/chain.log" 2>&1 ||
    { echo "loso-bench.sh: the chain failed on subject $s; see $dir/chain.log" >&2; exit 1; }
  "$score" "$dir/truth.jsonl" "$dir/with.jsonl" --label "subject $s, in the model"
  "$score" "$dir/truth.jsonl" "$dir/without.jsonl" --label "subject $s, held out"
done
