#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Where the phase errors of a decoded scene are: per truth person, per angle between the true
heading and the line of sight (camera centre to the person, on the ground; 0 walking straight
toward or away from the camera, 90 side-on), per age of the decoded track and per error of its
ground point. Walking truth frames are matched to the nearest decoded track within 1 m, as
locomotion-decode-score does, and the first second of every decoded track is left out; a
frame's phase is scored where the decoded mode is walking too (circular error, in phases).
Unmatched frames (the tracker lost the person, or is more than 1 m off) and frames in a decoded
track's first second are counted, not scored.
Only the standard library: runs wherever the benchmarks do.

usage: bench/phase-by-angle.py SCENE_DIR DECODED.jsonl [--fps F]
  SCENE_DIR  a rendered scene (truth.jsonl, camera.yml), e.g. BUILD/bench-scenes/toward_away_640
  DECODED    locomotiondecode's json-location output on that scene's video
"""
import json
import math
import re
import sys

PHASES = 16


def camera_centre(path):
    """The camera centre in the world, -R^T t, from a camera file's rvec and tvec."""
    text = open(path).read()

    def matrix(name):
        m = re.search(name + r':.*?data:\s*\[([^\]]*)\]', text, re.S)
        if not m:
            sys.exit(f"phase-by-angle.py: no {name} in {path} (the full form of a camera file)")
        return [float(x) for x in m.group(1).replace('\n', ' ').split(',') if x.strip()]

    r, t = matrix('rvec'), matrix('tvec')
    theta = math.sqrt(sum(x * x for x in r))
    k = [x / theta for x in r] if theta > 0 else [0.0, 0.0, 0.0]
    K = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]]
    KK = [[sum(K[i][m] * K[m][j] for m in range(3)) for j in range(3)] for i in range(3)]
    R = [[(i == j) + math.sin(theta) * K[i][j] + (1 - math.cos(theta)) * KK[i][j]
          for j in range(3)] for i in range(3)]
    return [-sum(R[m][i] * t[m] for m in range(3)) for i in range(3)]


def within(errors, n):
    return 100.0 * sum(e <= n for e in errors) / len(errors) if errors else 0.0


def line(label, total, unmatched, young, errors):
    if not errors:
        return f"| {label} | {total} | {unmatched} | {young} | 0 | | | |"
    return (f"| {label} | {total} | {unmatched} | {young} | {len(errors)} | {within(errors, 1):.1f} % | "
            f"{within(errors, 2):.1f} % | {sum(e == PHASES // 2 for e in errors)} |")


def main():
    args = sys.argv[1:]
    fps = 25.0
    if '--fps' in args:
        i = args.index('--fps')
        fps = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    scene, decoded = args
    centre = camera_centre(scene + '/camera.yml')
    truth = [json.loads(x) for x in open(scene + '/truth.jsonl') if x.strip()]
    found = [json.loads(x) for x in open(decoded) if x.strip()]
    if len(truth) != len(found):
        sys.exit(f"phase-by-angle.py: {len(truth)} truth frames but {len(found)} decoded")
    first = {}
    # person, angle (deg), age (s), ground error (m) (both None: unmatched), phase error or None,
    # in the decoded track's first second
    rows = []
    for tf, df in zip(truth, found):
        for d in df['tracks']:
            first.setdefault(d['id'], df['frame'])
        taken = set()
        for t in tf['tracks']:
            if t['mode'] != 'walk' or t.get('visible', 1.0) < 0.5:
                continue
            g = t['ground']
            sight = math.atan2(g[1] - centre[1], g[0] - centre[0])
            a = abs((t['heading'] - sight + math.pi) % (2 * math.pi) - math.pi)
            angle = math.degrees(min(a, math.pi - a))
            best, best_d = None, 1.0
            for j, d in enumerate(df['tracks']):
                dist = math.hypot(d['ground'][0] - g[0], d['ground'][1] - g[1])
                if j not in taken and dist <= best_d:
                    best, best_d = j, dist
            if best is None:
                rows.append((t['id'], angle, None, None, None, False))
                continue
            taken.add(best)
            d = df['tracks'][best]
            age = (df['frame'] - first[d['id']]) / fps
            if age < 1.0:
                rows.append((t['id'], angle, age, best_d, None, True))
                continue
            error = None
            if d['mode'] == 'walk':
                e = abs(t['phase'] - d['phase']) % PHASES
                error = min(e, PHASES - e)
            rows.append((t['id'], angle, age, best_d, error, False))

    head = ("| {} | walking frames | unmatched | first second | phase scored | ±1 | ±2 | "
            "half-cycle |\n|---|---:|---:|---:|---:|---:|---:|---:|")

    def table(title, groups):
        print(f"\n{head.format(title)}")
        for label, sel in groups:
            sel = list(sel)
            errors = [r[4] for r in sel if r[4] is not None]
            print(line(label, len(sel), sum(r[2] is None for r in sel), sum(r[5] for r in sel),
                       errors))

    people = sorted({r[0] for r in rows})
    # Lists, not generators: each group must be filtered with its own bounds.
    table("truth person", [(str(p), [r for r in rows if r[0] == p]) for p in people] +
          [("all", rows)])
    table("angle to the line of sight",
          [(f"{lo}-{lo + 15}°", [r for r in rows if lo <= r[1] < lo + 15])
           for lo in range(0, 90, 15)])
    seen = [r for r in rows if r[2] is not None and not r[5]]
    table("age of the decoded track",
          [(label, [r for r in seen if lo <= r[2] < hi])
           for label, lo, hi in (("1-2 s", 1, 2), ("2-4 s", 2, 4), ("4 s and more", 4, math.inf))])
    table("ground point off by",
          [(label, [r for r in seen if lo <= r[3] < hi])
           for label, lo, hi in (("under 0.2 m", 0, 0.2), ("0.2-0.4 m", 0.2, 0.4),
                                 ("0.4-1 m", 0.4, math.inf))])


if __name__ == '__main__':
    main()
