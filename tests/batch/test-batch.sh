#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# scripts/batch.sh on a folder of three short videos (two rendered scenes, each with its camera
# as NAME.yml, and the first 30 frames of vtest.avi with the PETS camera), two at a time: one
# JSON Lines file with a line per frame and a BVH file per person for each video; a second run
# skips them all, and a run after one output was removed and another left half-written redoes
# just those two.
# Usage: test-batch.sh SOURCE_DIR LOCOMOTION_SCENE WORK_DIR
set -euo pipefail
source=$1 scene_tool=$2 work=$3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work" && mkdir -p "$work/videos"
export GST_DEBUG_NO_COLOR=1

for s in crossing_small walk_small; do
  "$scene_tool" render "$source/tests/scenes/$s.json" -o "$work/scene-$s" > /dev/null
  cp "$work/scene-$s/video.avi" "$work/videos/$s.avi"
  cp "$work/scene-$s/camera.yml" "$work/videos/$s.yml"
done
# Exactly the first 30 frames of vtest.avi. identity's eos-after answers EOS to one buffer only and
# passes the later ones: a decoder that still has frames to push (more of them on a loaded
# machine) let 747 frames into the clip once. So a few more than 30 are decoded to files and
# frames 0-29 are muxed from those.
mkdir -p "$work/vtest-frames"
gst-launch-1.0 -q filesrc location=/usr/share/doc/opencv-doc/examples/data/vtest.avi ! decodebin \
  ! identity eos-after=41 ! videoconvert ! jpegenc \
  ! multifilesink location="$work/vtest-frames/%04d.jpg" 2> /dev/null
gst-launch-1.0 -q multifilesrc location="$work/vtest-frames/%04d.jpg" start-index=0 stop-index=29 \
  caps="image/jpeg,framerate=10/1" ! jpegdec ! jpegenc ! avimux \
  ! filesink location="$work/videos/vtest-30.avi" 2> /dev/null
cp "$source/examples/cameras/pets09-view001.yml" "$work/videos/vtest-30.yml"

start=$SECONDS
"$source/scripts/batch.sh" -j 2 "$work/videos" "$work/out" > "$work/run1.txt" 2>&1 ||
  { cat "$work/run1.txt"; fail "batch.sh failed"; }
cat "$work/run1.txt"
echo "three videos on two cores: $((SECONDS - start)) s"
grep -q "^batch: 3 videos, 0 already done, 3 to run, 2 at a time$" "$work/run1.txt" || fail "no plan line"
[ "$(grep -c '^batch: \[[1-3]/3 done\]' "$work/run1.txt")" -eq 3 ] || fail "not a progress line per video"
grep -q '^batch: \[3/3 done\]' "$work/run1.txt" || fail "the last progress line does not say 3/3"
expect() { # NAME FRAMES MIN_PEOPLE
  local dir="$work/out/$1" lines bvh
  [ -d "$dir" ] || fail "no output folder for $1"
  lines=$(wc -l < "$dir/states.jsonl")
  [ "$lines" -eq "$2" ] || fail "$1: $lines JSON lines for $2 frames"
  python3 -c 'import json,sys; [json.loads(l) for l in open(sys.argv[1])]' "$dir/states.jsonl" ||
    fail "$1: states.jsonl is not JSON Lines"
  bvh=$(find "$dir" -name 'track-*.bvh' | wc -l)
  [ "$bvh" -ge "$3" ] || fail "$1: $bvh BVH files, expected at least $3"
  for f in "$dir"/track-*.bvh; do
    [ "$(head -n 1 "$f" | tr -d '\r')" = HIERARCHY ] || fail "$f is not BVH"
  done
  echo "$1: $lines lines, $bvh BVH files"
}
expect crossing_small "$(wc -l < "$work/scene-crossing_small/truth.jsonl")" 2
expect walk_small "$(wc -l < "$work/scene-walk_small/truth.jsonl")" 1
expect vtest-30 30 1
[ -z "$(find "$work/out" -name '*.partial')" ] || fail "a .partial folder was left behind"

# Resumable: nothing to do the second time, outputs untouched.
stamp=$(stat -c %Y "$work/out/walk_small/states.jsonl")
"$source/scripts/batch.sh" -j 2 "$work/videos" "$work/out" > "$work/run2.txt" 2>&1 || fail "second run failed"
cat "$work/run2.txt"
grep -q "^batch: 3 videos, 3 already done, 0 to run" "$work/run2.txt" || fail "the second run did not skip"
[ "$(stat -c %Y "$work/out/walk_small/states.jsonl")" = "$stamp" ] || fail "a finished output was rewritten"

# One output removed, one interrupted half-way (its partial folder left): only those two run.
rm -rf "$work/out/crossing_small"
mv "$work/out/vtest-30" "$work/out/.vtest-30.partial"
"$source/scripts/batch.sh" -j 2 "$work/videos" "$work/out" > "$work/run3.txt" 2>&1 || fail "third run failed"
cat "$work/run3.txt"
grep -q "^batch: 3 videos, 1 already done, 2 to run" "$work/run3.txt" || fail "the third run did not redo two"
expect crossing_small "$(wc -l < "$work/scene-crossing_small/truth.jsonl")" 2
expect vtest-30 30 1
[ "$(stat -c %Y "$work/out/walk_small/states.jsonl")" = "$stamp" ] || fail "a finished output was rewritten"
echo "PASS"
