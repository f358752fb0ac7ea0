#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The Python example examples/loco_print.py on a rendered scene: it reads the metas through
# GObject introspection (GstLocomotion-1.0) and prints exactly what the C example prints; then the
# introspected accessors of the joints and the skeleton give a person's pose, and the flow's
# accessor reads every sample of a field and nothing beyond it.
# Usage: test-loco-print-py.sh LOCO_PRINT.py LOCO_PRINT LOCOMOTION_SCENE SCENE.json OUT_DIR TYPELIB_DIR LIB_DIR
set -eu
py=$1 print=$2 scene_tool=$3 scene=$4 out=$5 typelibs=$6 libs=$7
rm -rf "$out" && mkdir -p "$out"
export GI_TYPELIB_PATH="$typelibs${GI_TYPELIB_PATH:+:$GI_TYPELIB_PATH}"
export LD_LIBRARY_PATH="$libs${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export GST_DEBUG_NO_COLOR=1
# Debian's python3-gi serves Debian's interpreter: take it where another python3 comes first.
python=
for p in python3 /usr/bin/python3; do
  if "$p" -c 'import gi' 2> /dev/null; then python=$p; break; fi
done
[ -n "$python" ] || { echo "FAIL: no python3 with the gi module (Debian: python3-gi)"; exit 1; }
"$scene_tool" render "$scene" -o "$out" > /dev/null
"$python" "$py" "$out/video.avi" "$out/camera.yml" > "$out/print-py.txt" 2> "$out/print-py.err" ||
  { tail "$out/print-py.err"; echo "FAIL: loco_print.py failed"; exit 1; }
tail -n 1 "$out/print-py.err"
frames=$(wc -l < "$out/truth.jsonl")
grep -q "^$frames frames$" "$out/print-py.err" || { echo "FAIL: not every frame came out"; exit 1; }
lines=$(wc -l < "$out/print-py.txt")
walks=$(grep -c ' walk ' "$out/print-py.txt" || true)
echo "$lines person-frames printed, $walks walking ($frames frames, 2 people walking)"
[ "$lines" -ge "$frames" ] || { echo "FAIL: too few person-frames"; exit 1; }
[ $((walks * 2)) -ge "$lines" ] || { echo "FAIL: fewer than half the person-frames walk"; exit 1; }
# The same lines as the C example's, which reads the same metas through the C API.
"$print" "$out/video.avi" "$out/camera.yml" > "$out/print-c.txt" 2> "$out/print-c.err"
diff "$out/print-c.txt" "$out/print-py.txt" > "$out/diff.txt" ||
  { head -n 20 "$out/diff.txt"; echo "FAIL: Python and C print different states"; exit 1; }
echo "Python and C print the same $lines lines"

# The pose through the accessors: the hips of a walking person are about half their height up,
# the head above them, their projections inside the 160x120 frame, and every bone joins two
# distinct joints.
"$python" - "$out/video.avi" "$out/camera.yml" <<'PY'
import sys
import gi
gi.require_version("Gst", "1.0")
gi.require_version("GstLocomotion", "1.0")
from gi.repository import Gst, GstLocomotion as L

Gst.init(None)
p = Gst.parse_launch(f'filesrc location="{sys.argv[1]}" ! decodebin ! videoconvert ! bgsub ! '
                     f'humantrack camera="{sys.argv[2]}" ! motionflow ! locomotiondecode ! '
                     'appsink name=sink sync=false')
sink = p.get_by_name("sink")
p.set_state(Gst.State.PLAYING)
checked = 0
flow_fields = flow_valid = flow_moved = 0
while (sample := sink.emit("pull-sample")) is not None:
    states = L.buffer_get_loco_state_meta(sample.get_buffer())
    tracks = L.buffer_get_loco_track_meta(sample.get_buffer())
    # The flow through its bounds-checked accessor: every sample of a field reads, none past it.
    flow = L.buffer_get_loco_flow_meta(sample.get_buffer())
    for i in range(flow.n_fields if flow and flow_fields < 20 else 0):
        f = flow.get_field(i)
        assert tracks.find(f.tracking_id) is not None, f.tracking_id
        for r in range(f.rows):
            for c in range(f.cols):
                ok, dx, dy, valid = flow.get_vector(i, c, r)
                assert ok and abs(dx) < 20 and abs(dy) < 20, (ok, dx, dy)
                flow_valid += bool(valid)
                flow_moved += bool(valid) and dx * dx + dy * dy > 0.25
        assert flow.get_vector(i, f.cols, 0)[0] is False
        assert flow.get_vector(i, 0, f.rows)[0] is False
        flow_fields += 1
    if flow is not None:
        assert flow.get_vector(flow.n_fields, 0, 0)[0] is False
        assert flow.get_field(flow.n_fields) is None
    for i in range(states.n_states if states else 0):
        s = states.get_state(i)
        t = tracks.find(s.tracking_id)
        ok, hx, hy, hz = s.get_joint_3d(L.Joint.JOINT_HIPS)
        ok2, qx, qy, qz = s.get_joint_3d(L.Joint.JOINT_HEAD)
        ok3, u, v = s.get_joint_2d(L.Joint.JOINT_HIPS)
        assert ok and ok2 and ok3
        assert 0.35 * t.height < hz < 0.7 * t.height, (hz, t.height)
        assert qz > hz + 0.3, (qz, hz)
        assert abs(hx - t.ground_x) < 0.6 and abs(hy - t.ground_y) < 0.6, (hx, hy, t.ground_x, t.ground_y)
        assert -20 < u < 180 and -20 < v < 140, (u, v)
        assert s.get_joint_3d(L.Joint.N_JOINTS)[0] is False
        checked += 1
p.set_state(Gst.State.NULL)
pairs = []
while True:
    ok, a, b = L.skeleton_get_pair(len(pairs))
    if not ok:
        break
    assert a != b
    pairs.append((a, b))
assert len(pairs) == L.Joint.N_JOINTS - 1, len(pairs)
assert checked > 50, checked
# Walking people: a fair share of the measured samples (legs, arms) moved half a pixel or more.
# (Fields are read until 20 are, a whole buffer at a time: one more when two people arrive.)
assert 20 <= flow_fields <= 21 and flow_valid > 400 and flow_moved > flow_valid / 2, \
    (flow_fields, flow_valid, flow_moved)
print(f"joints through the accessors: {checked} person-frames, hips and head where a person's are; "
      f"{len(pairs)} bones; flow: {flow_valid} measured vectors in {flow_fields} fields, "
      f"{flow_moved} moved")
PY
# An error before the first frame ends the Python app too, with the element's message.
echo "not a camera" > "$out/bad-camera.yml"
status=0
timeout 60 "$python" "$py" "$out/video.avi" "$out/bad-camera.yml" > /dev/null 2> "$out/bad.err" ||
  status=$?
[ "$status" -ne 124 ] || { echo "FAIL: loco_print.py hung on a bad camera file"; exit 1; }
[ "$status" -ne 0 ] || { echo "FAIL: loco_print.py accepted a bad camera file"; exit 1; }
grep -q "^error: " "$out/bad.err" || { echo "FAIL: no error printed"; tail "$out/bad.err"; exit 1; }
echo "loco_print.py on a bad camera file: $(grep '^error: ' "$out/bad.err" | cut -c1-100)"
echo "PASS"
