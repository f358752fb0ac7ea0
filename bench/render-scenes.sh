#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Renders every benchmark scene (bench/scenes/*.json) with locomotion-scene and prints how long
# each took. Usage: bench/render-scenes.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  meson build folder holding tools/locomotion-scene (default: build)
#   OUT_DIR    where the videos go, one folder per scene (default: BUILD_DIR/bench-scenes)
# The motion capture comes from data/mocap (the shipped CMU clips) and $LOCOMOTION_SHARED_DIR/mocap
# (default: ../shared next to the source tree: the Xia and SFU clips some scenes use). Generated videos are not committed: they regenerate from the scene files.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
source_dir=$(dirname "$here")
build=${1:-"$source_dir/build"}
out=${2:-"$build/bench-scenes"}
tool="$build/tools/locomotion-scene"
if [ ! -x "$tool" ]; then
  echo "render-scenes.sh: $tool not found; build first (ninja -C $build tools/locomotion-scene)" >&2
  exit 2
fi
: "${LOCOMOTION_SHARED_DIR:=$(dirname "$source_dir")/shared}"
export LOCOMOTION_SHARED_DIR
: "${LOCOMOTION_MOCAP_PATH:=$source_dir/data/mocap}"
export LOCOMOTION_MOCAP_PATH
status=0
for scene in "$here"/scenes/*.json; do
  name=$(basename "$scene" .json)
  start=$(date +%s.%N)
  if "$tool" render "$scene" -o "$out/$name" >/dev/null; then
    end=$(date +%s.%N)
    frames=$(wc -l < "$out/$name/truth.jsonl")
    awk -v n="$name" -v s="$start" -v e="$end" -v f="$frames" \
      'BEGIN { t = e - s; printf "%-28s %5d frames %7.2f s %7.1f frames/s%s\n", n, f, t, f / t, (t > 60 ? "  SLOWER THAN 60 s" : "") }'
  else
    echo "$name: FAILED" >&2
    status=1
  fi
done
exit $status
