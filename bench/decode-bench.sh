#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Decoding accuracy on every benchmark scene (bench/scenes/*.json): renders the scene if needed,
# runs the whole chain bgsub ! humantrack ! motionflow once with gst-launch-1.0, its flow through
# a tee to a locomotiondecode with latency 0 and one with the default latency (phase smoothing
# on), and prints per scene a Markdown table (locomotion-decode-score) with a row per
# configuration: latency 0, default latency, offline (whole-sequence Viterbi at EOS), offline +
# smoothed phase. The first row scores the truth against itself, a check of the scoring (it must
# read 100 %). With DECODE_BENCH_COMPARE="PROPERTIES" set, a third locomotiondecode with those
# properties (e.g. "model=old.json stand-template=false speed-window=0") adds a row "compared".
# DECODE_BENCH_FLOW="PROPERTIES" sets motionflow's (e.g. "search=coarse-to-fine"): the flow feeds
# every decoder, so that is a separate run (into another OUT_DIR to keep both).
# Usage: bench/decode-bench.sh [BUILD_DIR] [OUT_DIR] [SCENE...]
#   BUILD_DIR  meson build folder (default: build)
#   OUT_DIR    one folder per scene with the video, truth and decoded files
#              (default: BUILD_DIR/bench-scenes, shared with render-scenes.sh and track-bench.sh)
#   SCENE      names of bench/scenes/*.json to run, without .json (default: all)
# The motion capture comes from data/mocap (the shipped CMU clips) and $LOCOMOTION_SHARED_DIR/mocap
# (default: ../shared next to the source tree: the Xia and SFU clips some scenes use).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-scenes"}
if [ $# -gt 2 ]; then shift 2; else set --; fi
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
: "${LOCOMOTION_MOCAP_PATH:=$source_dir/data/mocap}"
export LOCOMOTION_MOCAP_PATH
export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"

fail() {
  echo "decode-bench.sh: $*" >&2
  exit 2
}

scene_tool="$build/tools/locomotion-scene"
score="$build/bench/locomotion-decode-score"
for tool in "$scene_tool" "$score"; do
  [ -x "$tool" ] || fail "$tool not found; build first (ninja -C $build)"
done
command -v gst-launch-1.0 >/dev/null 2>&1 ||
  fail "gst-launch-1.0 not found; install gstreamer1.0-tools"
have_decoder=yes
if ! gst-inspect-1.0 locomotiondecode >/dev/null 2>&1; then
  have_decoder=no
  echo "decode-bench.sh: the element locomotiondecode is not in $build/gst (is the plugin" \
    "built?); only the truth self-check rows are printed" >&2
fi

# The scene's frame rate: its "fps" key, 25 when absent (as locomotion-scene reads it).
scene_fps() {
  fps=$(sed -n 's/.*"fps"[[:space:]]*:[[:space:]]*\([0-9.][0-9.]*\).*/\1/p' "$1" | head -n 1)
  echo "${fps:-25}"
}

# chain_props SCENE ELEMENT: the properties SCENE's .chain file (beside it, if any) gives
# ELEMENT, from its lines "ELEMENT: PROPS" (the settings a scene needs, e.g. treadmill footage).
chain_props() {
  chain="${1%.json}.chain"
  [ -f "$chain" ] || return 0
  sed -n "s/^$2:[[:space:]]*//p" "$chain" | tr '\n' ' '
}

# run_chain SCENE_DIR LOG: the whole chain on a scene folder's video, gst-launch's output in LOG;
# writes decode-lat0.jsonl, decode-offline.jsonl, decode-default.jsonl,
# decode-offline-smooth.jsonl (and decode-compare.jsonl) into SCENE_DIR.
run_chain() {
  d=$1
  chain_log=$2
  compare=""
  [ -z "${DECODE_BENCH_COMPARE:-}" ] ||
    compare="t. ! queue max-size-buffers=0 max-size-time=0 max-size-bytes=0 ! locomotiondecode $decoder_props $DECODE_BENCH_COMPARE json-location=$d/decode-compare.jsonl ! fakesink"
  # shellcheck disable=SC2086 # $compare and the scene's properties are words of the pipeline
  if ! gst-launch-1.0 -q filesrc location="$d/video.avi" ! decodebin ! videoconvert ! \
    bgsub $bgsub_props ! humantrack camera="$d/camera.yml" $humantrack_props ! \
    motionflow ${DECODE_BENCH_FLOW:-} $motionflow_props ! tee name=t \
    t. ! queue max-size-buffers=0 max-size-time=0 max-size-bytes=0 ! locomotiondecode latency=0 \
    $decoder_props \
    json-location="$d/decode-lat0.jsonl" offline-json-location="$d/decode-offline.jsonl" ! fakesink \
    t. ! queue max-size-buffers=0 max-size-time=0 max-size-bytes=0 ! locomotiondecode $decoder_props \
    json-location="$d/decode-default.jsonl" smooth-phase=true \
    offline-json-location="$d/decode-offline-smooth.jsonl" ! fakesink $compare \
    >"$chain_log" 2>&1; then
    echo "decode-bench.sh: the chain failed on $d; last lines of $chain_log:" >&2
    tail -n 20 "$chain_log" >&2
    return 1
  fi
}

if [ $# -eq 0 ]; then
  set -- "$here"/scenes/*.json
else
  for name in "$@"; do
    [ -f "$here/scenes/$name.json" ] || fail "no scene $here/scenes/$name.json"
  done
fi

status=0
for scene in "$@"; do
  [ -f "$scene" ] || scene="$here/scenes/$scene.json"
  name=$(basename "$scene" .json)
  dir="$out/$name"
  fps=$(scene_fps "$scene")
  if [ ! -s "$dir/truth.jsonl" ] || [ ! -s "$dir/video.avi" ] ||
    [ -n "$(find "$scene" -newer "$dir/truth.jsonl")" ]; then
    echo "decode-bench.sh: rendering $name" >&2
    if ! "$scene_tool" render "$scene" -o "$dir" >/dev/null; then
      echo "decode-bench.sh: rendering $scene FAILED" >&2
      status=1
      continue
    fi
  fi
  echo
  echo "### $name ($fps fps)"
  echo
  "$score" --header
  "$score" "$dir/truth.jsonl" "$dir/truth.jsonl" --fps "$fps" --label "truth vs truth (check)" ||
    status=1
  [ "$have_decoder" = yes ] || { status=3; continue; }
  rm -f "$dir"/decode-lat0.jsonl "$dir"/decode-offline.jsonl "$dir"/decode-default.jsonl \
    "$dir"/decode-offline-smooth.jsonl "$dir"/decode-compare.jsonl
  bgsub_props=$(chain_props "$scene" bgsub)
  humantrack_props=$(chain_props "$scene" humantrack)
  motionflow_props=$(chain_props "$scene" motionflow)
  decoder_props=$(chain_props "$scene" locomotiondecode)
  [ -z "$bgsub_props$humantrack_props$motionflow_props$decoder_props" ] ||
    echo "(with the scene's settings: bgsub $bgsub_props; humantrack $humantrack_props;" \
      "motionflow $motionflow_props; locomotiondecode $decoder_props)"
  if ! run_chain "$dir" "$dir/decode.log"; then
    status=1
    continue
  fi
  runs="lat0:latency 0
default:default latency
offline:offline
offline-smooth:offline + smooth phase"
  [ -z "${DECODE_BENCH_COMPARE:-}" ] || runs="$runs
compare:compared ($DECODE_BENCH_COMPARE)"
  while IFS= read -r run; do
    file="$dir/decode-${run%%:*}.jsonl"
    if [ ! -s "$file" ]; then
      echo "decode-bench.sh: $file was not written by locomotiondecode" >&2
      status=1
      continue
    fi
    "$score" "$dir/truth.jsonl" "$file" --fps "$fps" --label "${run#*:}" </dev/null || status=1
  done <<EOF_RUNS
$runs
EOF_RUNS
done
exit $status
