#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# Runs the whole chain (bgsub ! humantrack ! motionflow ! locomotiondecode) over every video of
# a folder, several at a time with GNU parallel: per video NAME.EXT, OUT/NAME/states.jsonl (the
# decisions of every frame as JSON Lines) and OUT/NAME/track-ID.bvh (each person's motion).
# Resumable: a video whose folder OUT/NAME is there is finished and skipped; a video is written
# into OUT/.NAME.partial and renamed when its pipeline has ended, so an interrupted run leaves no
# folder that looks finished. Prints a line per video as it finishes, and exits 1 if any failed.
#
# Usage: scripts/batch.sh [-j JOBS] [--camera FILE] [--framerate N/D] VIDEO_DIR OUT_DIR
#   -j JOBS        videos at a time (default: the number of cores)
#   --camera FILE  the camera of every video; otherwise NAME.yml beside the video when it is
#                  there, else humantrack's default camera (with a warning)
#   --framerate    the true capture rate where the containers' is wrong (e.g. 7/1 for vtest.avi)
# The plugin: the build tree's ($LOCOMOTION_BUILD_DIR, default build/) when it is built, else the
# one GStreamer finds (installed, or on GST_PLUGIN_PATH).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"

# One video (run by GNU parallel): batch.sh --one VIDEO, the rest from the environment.
if [ "${1:-}" = --one ]; then
  video=$2 out=$BATCH_OUT camera=$BATCH_CAMERA framerate=$BATCH_FRAMERATE total=$BATCH_TOTAL
  file=$(basename "$video")
  name=${file%.*}
  partial="$out/.$name.partial"
  rm -rf "$partial" && mkdir -p "$partial"
  [ -n "$camera" ] || { [ -f "${video%.*}.yml" ] && camera="${video%.*}.yml"; } || true
  track=(humantrack)
  [ -z "$camera" ] || track+=("camera=$camera")
  [ -z "$framerate" ] || track+=("framerate=$framerate")
  start=$SECONDS
  if gst-launch-1.0 -q filesrc location="$video" ! decodebin ! videoconvert ! bgsub \
    ! "${track[@]}" ! motionflow \
    ! locomotiondecode json-location="$partial/states.jsonl" bvh-location="$partial/track-%u.bvh" \
    ! fakesink sync=false > "$partial/log.txt" 2>&1; then
    rm -rf "${out:?}/$name"
    mv "$partial" "$out/$name"
    done=$(find "$out" -mindepth 1 -maxdepth 1 -type d ! -name '.*' | wc -l)
    frames=$(wc -l < "$out/$name/states.jsonl")
    bvh=$(find "$out/$name" -name 'track-*.bvh' | wc -l)
    echo "batch: [$done/$total done] $file: $frames frames, $bvh tracks, $((SECONDS - start)) s"
  else
    echo "batch: FAILED $file after $((SECONDS - start)) s; its log: $partial/log.txt" >&2
    tail -n 5 "$partial/log.txt" >&2
    exit 1
  fi
  exit 0
fi

jobs=$(nproc) camera="" framerate=""
while [ $# -gt 0 ]; do
  case $1 in
    -j) jobs=$2; shift 2 ;;
    --camera) camera=$(realpath "$2"); shift 2 ;;
    --framerate) framerate=$2; shift 2 ;;
    -h | --help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "batch: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -eq 2 ] || { echo "usage: $0 [-j JOBS] [--camera FILE] [--framerate N/D] VIDEO_DIR OUT_DIR" >&2; exit 2; }
in=$1 out=$2
[ -d "$in" ] || { echo "batch: $in is not a folder" >&2; exit 2; }
command -v parallel > /dev/null || { echo "batch: GNU parallel is missing (Debian: parallel)" >&2; exit 1; }
mkdir -p "$out"
out=$(realpath "$out")

build="${LOCOMOTION_BUILD_DIR:-build}"
case $build in /*) ;; *) build="$here/$build" ;; esac
if [ -f "$build/gst/libgstlocomotion.so" ]; then
  export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
fi
gst-inspect-1.0 locomotiondecode > /dev/null 2>&1 ||
  { echo "batch: GStreamer finds no locomotiondecode: build (scripts/setup.sh) or install the plugin" >&2; exit 1; }
# The generated scenes' and the default model's clips, when run from the source tree.
export LOCOMOTION_MOCAP_PATH="${LOCOMOTION_MOCAP_PATH:-$here/data/mocap}"

videos=() todo=()
while IFS= read -r -d '' v; do videos+=("$(realpath "$v")"); done < <(
  find "$in" -maxdepth 1 -type f \( -iname '*.avi' -o -iname '*.mp4' -o -iname '*.mkv' \
    -o -iname '*.mov' -o -iname '*.webm' -o -iname '*.ogv' -o -iname '*.mpg' \) -print0 | sort -z)
[ ${#videos[@]} -gt 0 ] || { echo "batch: no videos in $in" >&2; exit 1; }
for v in "${videos[@]}"; do
  name=$(basename "$v")
  [ -d "$out/${name%.*}" ] || todo+=("$v")
done
total=${#videos[@]}
echo "batch: $total videos, $((total - ${#todo[@]})) already done, ${#todo[@]} to run, $jobs at a time"
[ ${#todo[@]} -gt 0 ] || exit 0
start=$SECONDS
status=0
export BATCH_OUT="$out" BATCH_CAMERA="$camera" BATCH_FRAMERATE="$framerate" BATCH_TOTAL="$total"
printf '%s\0' "${todo[@]}" | parallel --will-cite -0 -j "$jobs" --line-buffer "$0" --one {} ||
  status=$?
done=$(find "$out" -mindepth 1 -maxdepth 1 -type d ! -name '.*' | wc -l)
failed=""
[ $status -eq 0 ] || failed=", $status failed (run again to retry them)"
echo "batch: $done of $total videos done, this run took $((SECONDS - start)) s$failed"
[ $status -eq 0 ]
