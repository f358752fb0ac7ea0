#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The example app examples/loco-print.c on a rendered scene: it runs the whole chain, reads the
# metas through the installed C API and prints each person's mode and phase per frame.
# Usage: test-loco-print.sh LOCO_PRINT LOCOMOTION_SCENE SCENE.json OUT_DIR
set -eu
print=$1 scene_tool=$2 scene=$3 out=$4
rm -rf "$out" && mkdir -p "$out"
"$scene_tool" render "$scene" -o "$out" > /dev/null
# No terminal colours in GStreamer's log lines: they end up in meson's XML report.
export GST_DEBUG_NO_COLOR=1
"$print" "$out/video.avi" "$out/camera.yml" > "$out/print.txt" 2> "$out/print.err"
tail -n 1 "$out/print.err"
frames=$(wc -l < "$out/truth.jsonl")
grep -q "^$frames frames$" "$out/print.err" || { echo "FAIL: not every frame came out"; exit 1; }
# Every line is well formed: frame N track ID MODE phase P state S confidence C at X Y m, V m/s.
bad=$(grep -cvE '^frame [0-9]+ track [0-9]+ (walk|run|stand) phase [0-9]+ state [0-9]+ confidence [01]\.[0-9]{2} at -?[0-9.]+ -?[0-9.]+ m, [0-9.]+ m/s$' "$out/print.txt" || true)
[ "$bad" -eq 0 ] || { echo "FAIL: $bad malformed lines"; head "$out/print.txt"; exit 1; }
# Both people walk throughout: most of the printed states are walking ones.
lines=$(wc -l < "$out/print.txt")
walks=$(grep -c ' walk ' "$out/print.txt" || true)
echo "$lines person-frames printed, $walks walking ($frames frames, 2 people walking)"
[ "$lines" -ge "$frames" ] || { echo "FAIL: too few person-frames"; exit 1; }
[ $((walks * 2)) -ge "$lines" ] || { echo "FAIL: fewer than half the person-frames walk"; exit 1; }
# An error before the first frame (a camera file that is not one) ends the app with the
# element's message and a failure status, not a wait for frames that never come.
echo "not a camera" > "$out/bad-camera.yml"
status=0
timeout 60 "$print" "$out/video.avi" "$out/bad-camera.yml" > /dev/null 2> "$out/bad.err" || status=$?
[ "$status" -ne 124 ] || { echo "FAIL: the app hung on a bad camera file"; exit 1; }
[ "$status" -ne 0 ] || { echo "FAIL: a bad camera file was accepted"; exit 1; }
grep -q "^error: " "$out/bad.err" || { echo "FAIL: no error printed"; tail "$out/bad.err"; exit 1; }
echo "a bad camera file: $(grep '^error: ' "$out/bad.err" | cut -c1-100)"
echo "PASS"
