#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Load benchmark (issue 15): a crowd of 50 people in view at once (bench/crowd/crowd50_1280.json,
# 1280x720, 12 s at 25 fps, rendered with locomotion-scene) through the whole chain
#   bgsub ! humantrack ! motionflow ! locomotiondecode ! skeletonoverlay
# (default properties, JSON Lines on, one streaming thread), timed per frame with pad probes
# (build/bench/locomotion-crowd). Prints the per-frame time (median, p95, max, per element),
# whether it stalled (EOS not reached, no progress for CROWD_WATCHDOG_S, or a frame slower than
# CROWD_STALL_MS that spent at least a quarter of it on the CPU: see crowd-report.py), the people tracked per frame against the truth's count and the peak resident
# memory; writes OUT_DIR/crowd.json. A benchmark, not a test: it does not fail on speed; it exits 1
# if the pipeline did not reach EOS.
#
# Usage: bench/crowd-bench.sh [BUILD_DIR] [OUT_DIR] [SCENE.json]
#   BUILD_DIR  meson build folder (default: build)
#   OUT_DIR    the rendered scene (OUT_DIR/NAME), times.tsv, states.jsonl, crowd.json
#              (default: BUILD_DIR/bench-crowd)
#   SCENE      another scene file (default: bench/crowd/crowd50_1280.json)
# Environment: CROWD_STALL_MS (2000), CROWD_WATCHDOG_S (120).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-crowd"}
scene=${3:-"$here/crowd/crowd50_1280.json"}
stall_ms=${CROWD_STALL_MS:-2000}
watchdog=${CROWD_WATCHDOG_S:-120}
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
: "${LOCOMOTION_MOCAP_PATH:=$source_dir/data/mocap}"
export LOCOMOTION_MOCAP_PATH

fail() {
  echo "crowd-bench.sh: $*" >&2
  exit 2
}
app="$build/bench/locomotion-crowd"
tool="$build/tools/locomotion-scene"
[ -x "$app" ] || fail "$app not found; build first (ninja -C $build bench/locomotion-crowd)"
[ -x "$tool" ] || fail "$tool not found; build first (ninja -C $build tools/locomotion-scene)"
[ -f "$build/gst/libgstlocomotion.so" ] || fail "no plugin in $build/gst; build first"
[ -f "$scene" ] || fail "no scene $scene"
command -v python3 >/dev/null 2>&1 || fail "python3 not found"
name=$(basename "$scene" .json)
dir="$out/$name"
mkdir -p "$out"
if [ ! -s "$dir/truth.jsonl" ] || [ -n "$(find "$scene" -newer "$dir/truth.jsonl")" ]; then
  start=$(date +%s)
  "$tool" render "$scene" -o "$dir" >/dev/null || fail "rendering $scene failed"
  echo "crowd-bench.sh: rendered $name in $(($(date +%s) - start)) s" >&2
fi
fps=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1])).get("fps", 25))' "$scene")

echo "crowd-bench.sh: $name through the chain, $(date -u '+%H:%M UTC'), $(nproc) cores," \
  "load $(cut -d ' ' -f 1-3 /proc/loadavg)" >&2
rm -f "$out/states.jsonl"
status=0
GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}" \
  "$app" "$dir/video.avi" "$dir/camera.yml" "$out/states.jsonl" "$out/times.tsv" "$watchdog" \
  2>"$out/crowd.log" || status=$?
tail -n 1 "$out/crowd.log" >&2
[ "$status" -eq 0 ] || { tail -n 20 "$out/crowd.log" >&2; echo "crowd-bench.sh: the run failed" \
  "(status $status; $out/crowd.log)" >&2; }
python3 "$here/crowd-report.py" "$out/times.tsv" "$dir/truth.jsonl" "$out/crowd.json" "$name" \
  "$fps" "$stall_ms" || status=1
echo "crowd-bench.sh: $out/crowd.json" >&2
exit "$status"
