#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Tracking and walk/stand accuracy of the whole chain on real footage: vtest.avi (PETS 2009 S2.L1
# view 1, Debian's opencv-doc) against the real ground truth of its first 400 frames, the
# development half (../shared/pets09/S2L1-View_001-truth-frames-0-399.jsonl; development data,
# not shipped: the bench says so and stops when it is absent). Prints CLEAR MOT, IDF1, the
# walk/stand confusion, its balanced accuracy and the confidence reliability table
# (locomotion-real-score). Frames 400-794 are scored elsewhere: tune on nothing else than 0-399.
# Usage: bench/real-bench.sh [BUILD_DIR] [OUT_DIR] [-- LOCOMOTIONDECODE_PROPERTY...]
# Environment: REAL_BENCH_FLOW, motionflow's properties (e.g. "search=coarse-to-fine").
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-real"}
if [ $# -gt 2 ]; then shift 2; [ "${1:-}" = "--" ] && shift; else set --; fi
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
video=/usr/share/doc/opencv-doc/examples/data/vtest.avi
truth="$LOCOMOTION_SHARED_DIR/pets09/S2L1-View_001-truth-frames-0-399.jsonl"
score="$build/bench/locomotion-real-score"

fail() {
  echo "real-bench.sh: $*" >&2
  exit 2
}
[ -x "$score" ] || fail "$score not found; build first (ninja -C $build)"
[ -f "$video" ] || fail "$video not found; install opencv-doc (scripts/setup.sh does)"
[ -f "$truth" ] || fail "$truth not found: the real ground truth is development data beside the" \
  "checkout (set LOCOMOTION_SHARED_DIR); nothing was scored"
mkdir -p "$out"
log="$out/chain.log"
# shellcheck disable=SC2086 # $REAL_BENCH_FLOW is words of the pipeline
if ! gst-launch-1.0 -q filesrc location="$video" ! decodebin ! videoconvert ! bgsub ! \
  humantrack camera="$source_dir/examples/cameras/pets09-view001.yml" framerate=7/1 ! \
  motionflow ${REAL_BENCH_FLOW:-} ! locomotiondecode json-location="$out/states.jsonl" \
  offline-json-location="$out/states-offline.jsonl" "$@" ! fakesink >"$log" 2>&1; then
  tail -n 20 "$log" >&2
  fail "the chain failed on $video; the log is $log"
fi
echo "### vtest.avi frames 0-399, streaming (default latency)"
echo
"$score" --name vtest --first 0 --last 399 "$truth" "$out/states.jsonl"
echo
echo "### vtest.avi frames 0-399, offline (whole-sequence Viterbi)"
echo
"$score" --name "vtest offline" --first 0 --last 399 "$truth" "$out/states-offline.jsonl"
