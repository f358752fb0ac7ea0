#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Writes bench/crowd/crowd50_1280.json, the crowd of bench/crowd-bench.sh: 50 people in view at
# once at 1280x720, in five rows across the view (7, 9, 10, 11 and 13 people from 8 m to 20 m),
# each row walking to and fro along itself (alternate rows the other way), 2 s each way, for
# 12 s; every fifth person stands in two of the stretches and every seventh jogs one back.
# Checks, with the same pinhole camera, that every person's feet and head stay in the frame for
# the whole scene (the truth's count per frame is the check that matters: crowd-bench.sh prints it).
import json
import math
import os

W, H = 1280, 720
F, CAM_H, TILT = 900.0, 6.0, 25.0
ROWS = [(8.0, 7), (11.0, 9), (14.0, 10), (17.0, 11), (20.0, 13)]
LEG_S = 2.0      # seconds per walk to one side
TRAVEL = 2.9     # metres covered in LEG_S at about 1.45 m/s
HEIGHTS = [1.62, 1.7, 1.78, 1.66, 1.84, 1.58, 1.74]


def project(x, y, z):
    t = math.radians(TILT)
    # camera at (0, 0, CAM_H) looking along +Y, pitched down by TILT
    dx, dy, dz = x, y, z - CAM_H
    forward = dy * math.cos(t) - dz * math.sin(t)
    down = -(dz * math.cos(t) + dy * math.sin(t))
    return W / 2 + F * dx / forward, H / 2 + F * down / forward


def half_width(d):
    """Lateral half-width (m) of the view on the ground at depth d."""
    t = math.radians(TILT)
    forward = d * math.cos(t) + CAM_H * math.sin(t)
    return (W / 2) * forward / F


people = []
pid = 0
for r, (depth, count) in enumerate(ROWS):
    direction = 0 if r % 2 == 0 else 180
    usable = 2 * (half_width(depth) - 0.8) - TRAVEL
    spacing = usable / (count - 1)
    x0 = -usable / 2 - (TRAVEL / 2 if direction == 0 else -TRAVEL / 2)
    for k in range(count):
        pid += 1
        x = x0 + k * spacing
        back = direction + 180
        there = {"mode": "walk", "duration": LEG_S, "heading_deg": direction}
        again = {"mode": "walk", "duration": LEG_S, "heading_deg": back}
        if pid % 5 == 0:
            segs = [there, {"mode": "stand", "duration": LEG_S}, again,
                    {"mode": "stand", "duration": LEG_S}, there, again]
        elif pid % 7 == 0:
            segs = [there, again, there,
                    {"mode": "run", "duration": 1.0, "heading_deg": back},
                    {"mode": "stand", "duration": 1.0}, there, again]
        else:
            segs = [there, again] * 3
        # the first segment keeps the start heading
        segs = [dict(s) for s in segs]
        segs[0].pop("heading_deg", None)
        people.append({"id": pid, "height": HEIGHTS[pid % len(HEIGHTS)],
                       "start": [round(x, 3), depth], "heading_deg": direction,
                       "segments": segs})
        # in view at both ends of the walk, feet and head
        for xx in (x, x + (TRAVEL if direction == 0 else -TRAVEL)):
            for z in (0.0, 1.9):
                u, v = project(xx, depth, z)
                assert 0 <= u < W and 0 <= v < H, (pid, xx, depth, z, u, v)

assert pid == 50
scene = {
    "comment": "Crowd benchmark: 50 people in view at once in five rows (8-20 m), walking to and "
               "fro, some standing or jogging a while; 1280x720, 12 s (bench/crowd-bench.sh; "
               "written by bench/crowd/make-scene.py).",
    "camera": {"focal_length_px": F, "camera_height_m": CAM_H, "tilt_deg": TILT},
    "resolution": [W, H],
    "fps": 25,
    "duration": 12,
    "seed": 5050,
    "max_turn_rate_deg": 720,
    "degradations": {"noise_sigma": 2.5, "blur_sigma": 0.6, "jpeg_quality": 85},
    "people": people,
}
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "crowd50_1280.json")
with open(out, "w") as f:
    f.write("{\n")
    keys = [k for k in scene if k != "people"]
    for k in keys:
        f.write("  %s: %s,\n" % (json.dumps(k), json.dumps(scene[k])))
    f.write('  "people": [\n')
    f.write(",\n".join("    " + json.dumps(p) for p in people))
    f.write("\n  ]\n}\n")
print(out)
