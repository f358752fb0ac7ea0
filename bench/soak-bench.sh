#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Soak benchmark (issue 15): an hour of stream time through the whole chain
#   bgsub ! humantrack ! motionflow ! locomotiondecode ! skeletonoverlay
# (default properties, locomotiondecode's JSON Lines output on), as fast as it goes, and the
# resident memory of the process every minute of stream time and every minute of wall time.
# The input is vtest.avi (Debian's opencv-doc, with the shipped PETS camera, at its true 7 fps)
# looped into one continuous stream (build/bench/locomotion-soak: the chain sees timestamps and
# frame numbers that only increase; an hour is 25200 frames, 32 passes of its 795). It prints a
# table per minute, the speed against real time, the verdict on memory (flat: the median RSS of
# the last 5 stream minutes within 5 % of the median of the 5 after a 5-minute warm-up; see
# soak-report.py) and the check of the JSON Lines file (one valid line per frame, in order,
# growing every minute), and writes OUT_DIR/soak.json. A benchmark, not a test: it does not fail
# on speed or on memory; it exits 1 if the pipeline failed or the JSON Lines are not right.
#
# Usage: bench/soak-bench.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  meson build folder (default: build)
#   OUT_DIR    samples.tsv, states.jsonl, soak.log, soak.json (default: BUILD_DIR/bench-soak)
# Environment: SOAK_MINUTES (60, minutes of stream time), SOAK_VIDEO, SOAK_CAMERA and
# SOAK_FRAMERATE (another looped input: a video decodebin reads, its camera file and true rate
# N/D; e.g. a scene rendered with build/tools/locomotion-scene, its video.avi, camera.yml and
# 25/1), SOAK_WARMUP (5) and SOAK_WINDOW (5) minutes for the verdict, SOAK_WALL_SAMPLE_S (60).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-soak"}
minutes=${SOAK_MINUTES:-60}
video=${SOAK_VIDEO:-/usr/share/doc/opencv-doc/examples/data/vtest.avi}
camera=${SOAK_CAMERA:-"$source_dir/examples/cameras/pets09-view001.yml"}
rate=${SOAK_FRAMERATE:-7/1}
warmup=${SOAK_WARMUP:-5}
window=${SOAK_WINDOW:-5}
wall_sample=${SOAK_WALL_SAMPLE_S:-60}

fail() {
  echo "soak-bench.sh: $*" >&2
  exit 2
}
app="$build/bench/locomotion-soak"
[ -x "$app" ] || fail "$app not found; build first (ninja -C $build bench/locomotion-soak)"
[ -f "$build/gst/libgstlocomotion.so" ] || fail "no plugin in $build/gst; build first"
[ -f "$video" ] || fail "$video not found (vtest.avi: apt-get install opencv-doc)"
[ -f "$camera" ] || fail "camera file $camera not found"
command -v python3 >/dev/null 2>&1 || fail "python3 not found"
mkdir -p "$out"
rm -f "$out/states.jsonl"
# The input's name in the report: a rendered scene's video.avi by its folder's.
label=$(basename "$video")
[ "$label" != video.avi ] || label=$(basename "$(dirname "$video")")

echo "soak-bench.sh: $minutes min of $label at $rate looped through the chain," \
  "$(date -u '+%H:%M UTC'), $(nproc) cores, load $(cut -d ' ' -f 1-3 /proc/loadavg)" >&2
status=0
GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}" \
  "$app" "$video" "$camera" "$rate" "$minutes" "$out/states.jsonl" "$out/samples.tsv" \
  "$wall_sample" 2>"$out/soak.log" || status=$?
grep '^soak:' "$out/soak.log" | tail -n 1 >&2
[ "$status" -eq 0 ] || { tail -n 20 "$out/soak.log" >&2; echo "soak-bench.sh: the run failed" \
  "(status $status; $out/soak.log)" >&2; }
python3 "$here/soak-report.py" "$out/samples.tsv" "$out/states.jsonl" "$out/soak.json" \
  "$label" "$rate" "$warmup" "$window" || status=1
echo "soak-bench.sh: $out/soak.json" >&2
exit "$status"
