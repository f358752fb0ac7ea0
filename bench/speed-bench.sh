#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Speed of the chain against the decode floor and against a peer, in one run (issue 13).
#
# For each input (vtest.avi with the shipped PETS camera at 7 fps, and the generated scenes of
# bench/speed/*.json: 1, 3 and 10 people at 640x480 and 1280x720), it runs with gst-launch-1.0,
# alternating over SPEED_BENCH_REPS repetitions (default 3):
#   floor       filesrc ! decodebin ! videoconvert ! RGBA ! fakesink
#   peer        the floor with gst-plugins-bad's `segmentation method=mog2` (gstreamer1.0-opencv)
#   bgsub, humantrack, motionflow, locomotiondecode, skeletonoverlay: each prefix of the chain
#   queued      the chain to locomotiondecode with a queue after bgsub and after motionflow (three
#               streaming threads: the second core)
#   baseline    (with SPEED_BENCH_BASELINE=DIR, a folder holding another build's
#               libgstlocomotion.so) the whole chain through that plugin, for before/after in the
#               same run
# and prints per input a table: median CPU time (user + system: a shared machine disturbs it far
# less than wall time), its ratio to the floor and to the peer, the ms per frame each element adds
# (the difference between consecutive prefixes), wall time and its ratio, and peak resident
# memory; then the cost per extra person (the least-squares slope of ms per frame against
# people in view per frame over the 1/3/10-people scenes of one size). The same numbers go to
# OUT_DIR/speed.json. Timings are for comparing within one run only: the machine is shared.
#
# Usage: bench/speed-bench.sh [BUILD_DIR] [OUT_DIR] [INPUT...]
#   BUILD_DIR  meson build folder (default: build)
#   OUT_DIR    rendered scenes, raw timings, speed.json (default: BUILD_DIR/bench-speed)
#   INPUT      vtest and/or names of bench/speed/*.json without .json (default: all)
# Environment: SPEED_BENCH_REPS (3), SPEED_BENCH_BASELINE (see above), SPEED_BENCH_PROPS
# (properties for the chain's elements, e.g. "bgsub:scale=0.5 motionflow:search-range=7").
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-speed"}
if [ $# -gt 2 ]; then shift 2; else set --; fi
reps=${SPEED_BENCH_REPS:-3}
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
: "${LOCOMOTION_MOCAP_PATH:=$source_dir/data/mocap}"
export LOCOMOTION_MOCAP_PATH
plugin_path="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
vtest=/usr/share/doc/opencv-doc/examples/data/vtest.avi

fail() {
  echo "speed-bench.sh: $*" >&2
  exit 2
}
scene_tool="$build/tools/locomotion-scene"
[ -x "$scene_tool" ] || fail "$scene_tool not found; build first (ninja -C $build)"
[ -f "$build/gst/libgstlocomotion.so" ] || fail "no plugin in $build/gst; build first"
[ -x /usr/bin/time ] || fail "/usr/bin/time not found; install the Debian package time"
command -v python3 >/dev/null 2>&1 || fail "python3 not found"
command -v gst-launch-1.0 >/dev/null 2>&1 || fail "gst-launch-1.0 not found"
have_peer=yes
if ! gst-inspect-1.0 segmentation >/dev/null 2>&1; then
  have_peer=no
  echo "speed-bench.sh: no segmentation element (apt-get install gstreamer1.0-opencv); the" \
    "peer is left out" >&2
fi
if [ -n "${SPEED_BENCH_BASELINE:-}" ]; then
  [ -f "$SPEED_BENCH_BASELINE/libgstlocomotion.so" ] ||
    fail "SPEED_BENCH_BASELINE=$SPEED_BENCH_BASELINE holds no libgstlocomotion.so"
fi

# props ELEMENT: the SPEED_BENCH_PROPS words for that element, without their prefix.
props() {
  for w in ${SPEED_BENCH_PROPS:-}; do
    case $w in "$1":*) printf ' %s' "${w#"$1":}" ;; esac
  done
}

if [ $# -eq 0 ]; then
  set -- vtest
  for s in "$here"/speed/*.json; do set -- "$@" "$(basename "$s" .json)"; done
fi
mkdir -p "$out"
meta="$out/inputs.tsv"
raw="$out/runs.tsv"
printf 'input\tvideo\tcamera\tframerate\tframes\tpeople\n' >"$meta"
printf 'input\tconfig\trep\twall\tuser\tsys\trss_kb\n' >"$raw"

# Each input: its video, camera, true frame rate and the people in view per frame (from the
# truth: visible >= 0.5; vtest: from the PETS truth of frames 0-399 where it is present).
for name in "$@"; do
  if [ "$name" = vtest ]; then
    [ -f "$vtest" ] || fail "$vtest not found; install opencv-doc"
    video=$vtest
    camera="$source_dir/examples/cameras/pets09-view001.yml"
    rate=7/1
    truth="$LOCOMOTION_SHARED_DIR/pets09/S2L1-View_001-truth-frames-0-399.jsonl"
  else
    scene="$here/speed/$name.json"
    [ -f "$scene" ] || fail "no scene $scene"
    dir="$out/$name"
    if [ ! -s "$dir/truth.jsonl" ] || [ -n "$(find "$scene" -newer "$dir/truth.jsonl")" ]; then
      echo "speed-bench.sh: rendering $name" >&2
      "$scene_tool" render "$scene" -o "$dir" >/dev/null || fail "rendering $scene failed"
    fi
    video="$dir/video.avi"
    camera="$dir/camera.yml"
    rate=""
    truth="$dir/truth.jsonl"
  fi
  frames=$(gst-launch-1.0 -v filesrc location="$video" ! decodebin ! fakesink silent=false 2>&1 |
    grep -c 'chain   \*\*\*' || true)
  python3 - "$name" "$video" "$camera" "$rate" "$frames" "$truth" >>"$meta" <<'EOF'
import json, os, sys
name, video, camera, rate, frames, truth = sys.argv[1:7]
people = float("nan")
if os.path.exists(truth):
    counts = []
    with open(truth) as f:
        for line in f:
            if line.strip():
                tracks = json.loads(line).get("tracks", [])
                counts.append(sum(1 for t in tracks if t.get("visible", 1.0) >= 0.5))
    people = sum(counts) / max(len(counts), 1)
print("\t".join([name, video, camera, rate, frames, "%.3f" % people]))
EOF
done

# run INPUT CONFIG REP: one timed gst-launch-1.0.
run() {
  input=$1 config=$2 rep=$3
  line=$(awk -F '\t' -v n="$input" '$1 == n' "$meta")
  video=$(echo "$line" | cut -f 2)
  camera=$(echo "$line" | cut -f 3)
  rate=$(echo "$line" | cut -f 4)
  track="humantrack camera=$camera${rate:+ framerate=$rate}$(props humantrack)"
  bg="bgsub$(props bgsub)"
  mf="motionflow$(props motionflow)"
  ld="locomotiondecode$(props locomotiondecode)"
  so="skeletonoverlay$(props skeletonoverlay)"
  path=$plugin_path
  case $config in
    floor) tail="video/x-raw,format=RGBA ! fakesink" ;;
    peer) tail="video/x-raw,format=RGBA ! segmentation method=mog2 ! fakesink" ;;
    bgsub) tail="$bg ! fakesink" ;;
    humantrack) tail="$bg ! $track ! fakesink" ;;
    motionflow) tail="$bg ! $track ! $mf ! fakesink" ;;
    locomotiondecode) tail="$bg ! $track ! $mf ! $ld ! fakesink" ;;
    skeletonoverlay) tail="$bg ! $track ! $mf ! $ld ! $so ! fakesink" ;;
    queued) tail="$bg ! queue ! $track ! $mf ! queue ! $ld ! fakesink" ;;
    baseline)
      tail="bgsub ! humantrack camera=$camera${rate:+ framerate=$rate} ! motionflow ! locomotiondecode ! fakesink"
      path="$SPEED_BENCH_BASELINE${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
      ;;
  esac
  log="$out/last-run.log"
  # shellcheck disable=SC2086 # $tail is words of the pipeline
  if ! GST_PLUGIN_PATH=$path /usr/bin/time -o "$out/time.txt" -f '%e %U %S %M' \
    gst-launch-1.0 -q filesrc location="$video" ! decodebin ! videoconvert ! $tail \
    >"$log" 2>&1; then
    tail -n 20 "$log" >&2
    fail "$config on $input failed (GST_PLUGIN_PATH=$path)"
  fi
  read -r wall user sys rss <"$out/time.txt"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$input" "$config" "$rep" "$wall" "$user" "$sys" "$rss" >>"$raw"
  printf '  %-18s %-17s rep %s: %6.2f s wall, %6.2f s CPU, %6.1f MB\n' "$input" "$config" "$rep" \
    "$wall" "$(echo "$user $sys" | awk '{ print $1 + $2 }')" \
    "$(echo "$rss" | awk '{ print $1 / 1024 }')" >&2
}

configs="floor"
[ "$have_peer" = no ] || configs="$configs peer"
configs="$configs bgsub humantrack motionflow locomotiondecode skeletonoverlay queued"
[ -z "${SPEED_BENCH_BASELINE:-}" ] || configs="$configs baseline"
# Repetitions outermost, so that every configuration sees the machine's moods alike.
rep=1
while [ "$rep" -le "$reps" ]; do
  for name in "$@"; do
    for config in $configs; do
      run "$name" "$config" "$rep"
    done
  done
  rep=$((rep + 1))
done

python3 "$here/speed-report.py" "$meta" "$raw" "$out/speed.json" "${SPEED_BENCH_PROPS:-}"
