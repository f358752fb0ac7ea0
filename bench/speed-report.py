#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""The table and JSON of bench/speed-bench.sh from its raw timings.

Usage: speed-report.py INPUTS.tsv RUNS.tsv OUT.json [PROPS]
Medians over the repetitions; ratios to the floor (decode + convert to RGBA) and to the peer
(segmentation method=mog2) of the same input in the same run; ms per frame of each element is
the difference between consecutive prefixes of the chain; the slope is the least-squares cost per
extra person in view, per frame, over the generated scenes of one frame size. The ratios, element
times and slopes are of CPU time (user + system), which a loaded, shared machine disturbs far
less than wall time; the wall times and their ratio to the floor are printed beside them (with
threads, wall time is what a live pipeline feels)."""

import csv
import json
import math
import re
import statistics
import sys

CHAIN = ["bgsub", "humantrack", "motionflow", "locomotiondecode", "skeletonoverlay"]


def read_tsv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f, delimiter="\t"))


def main():
    inputs_path, runs_path, out_path = sys.argv[1:4]
    props = sys.argv[4] if len(sys.argv) > 4 else ""
    inputs = read_tsv(inputs_path)
    runs = read_tsv(runs_path)
    result = {"properties": props, "inputs": {}}
    for inp in inputs:
        name = inp["input"]
        frames = int(inp["frames"] or 0)
        people = float(inp["people"])
        mine = [r for r in runs if r["input"] == name]
        configs = []
        for r in mine:
            if r["config"] not in configs:
                configs.append(r["config"])
        med = {}
        for c in configs:
            rs = [r for r in mine if r["config"] == c]
            med[c] = {
                "wall_s": statistics.median(float(r["wall"]) for r in rs),
                "cpu_s": statistics.median(float(r["user"]) + float(r["sys"]) for r in rs),
                "peak_rss_mb": max(float(r["rss_kb"]) for r in rs) / 1024.0,
                "walls_s": [float(r["wall"]) for r in rs],
            }
        floor = med.get("floor", {}).get("cpu_s")
        peer = med.get("peer", {}).get("cpu_s")
        floor_wall = med.get("floor", {}).get("wall_s")
        previous = "floor"
        for c in configs:
            m = med[c]
            m["x_floor"] = m["cpu_s"] / floor if floor else None
            m["x_peer"] = m["cpu_s"] / peer if peer else None
            m["x_floor_wall"] = m["wall_s"] / floor_wall if floor_wall else None
            m["ms_per_frame"] = 1000.0 * m["cpu_s"] / frames if frames else None
            if c in CHAIN and previous in med and frames:
                m["element_ms_per_frame"] = 1000.0 * (m["cpu_s"] - med[previous]["cpu_s"]) / frames
                previous = c
        result["inputs"][name] = {"frames": frames, "people_per_frame": people, "configs": med}

    # Slopes: per frame size, ms per frame against people in view per frame.
    slopes = {}
    for size in sorted({m.group(1) for n in result["inputs"] if (m := re.search(r"_(\d+)$", n))}):
        group = [(v["people_per_frame"], v["configs"], v["frames"])
                 for n, v in result["inputs"].items() if n.endswith("_" + size)]
        group = [g for g in group if not math.isnan(g[0]) and g[2] > 0]
        if len(group) < 2:
            continue
        entry = {}
        for label, parts in [("motionflow+locomotiondecode", ["motionflow", "locomotiondecode"]),
                             ("bgsub..locomotiondecode", ["floor", "locomotiondecode"])]:
            xs, ys = [], []
            for people, cfg, frames in group:
                if label.startswith("motionflow"):
                    if not all(p in cfg for p in ["humantrack", "locomotiondecode"]):
                        continue
                    ms = 1000.0 * (cfg["locomotiondecode"]["cpu_s"] - cfg["humantrack"]["cpu_s"]) / frames
                else:
                    if not all(p in cfg for p in parts):
                        continue
                    ms = 1000.0 * (cfg["locomotiondecode"]["cpu_s"] - cfg["floor"]["cpu_s"]) / frames
                xs.append(people)
                ys.append(ms)
            if len(xs) >= 2 and max(xs) > min(xs):
                mx, my = statistics.mean(xs), statistics.mean(ys)
                slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
                entry[label] = {"ms_per_person_frame": slope, "intercept_ms": my - slope * mx,
                                "points": list(zip(xs, ys))}
        slopes[size] = entry
    result["slopes"] = slopes
    with open(out_path, "w") as f:
        json.dump(result, f, indent=1)

    # The table.
    if props:
        print(f"properties: {props}")
    for name, v in result["inputs"].items():
        print()
        print(f"### {name}: {v['frames']} frames, {v['people_per_frame']:.2f} people in view per frame")
        print()
        print("| configuration | CPU s (median) | × floor | × peer | element ms/frame | wall s | wall × floor | peak RSS MB |")
        print("|---|---|---|---|---|---|---|---|")
        for c, m in v["configs"].items():
            def fmt(x, spec):
                return format(x, spec) if x is not None else "–"
            label = {"locomotiondecode": "… ! locomotiondecode", "motionflow": "… ! motionflow",
                     "humantrack": "bgsub ! humantrack", "skeletonoverlay": "… ! skeletonoverlay",
                     "baseline": "baseline chain (to locomotiondecode)",
                     "queued": "chain with queues (to locomotiondecode)"}.get(c, c)
            print(f"| {label} | {m['cpu_s']:.2f} | {fmt(m['x_floor'], '.2f')} | {fmt(m['x_peer'], '.2f')} | "
                  f"{fmt(m.get('element_ms_per_frame'), '.2f')} | {m['wall_s']:.2f} | "
                  f"{fmt(m['x_floor_wall'], '.2f')} | {m['peak_rss_mb']:.0f} |")
    for size, entry in slopes.items():
        for label, s in entry.items():
            pts = ", ".join(f"{x:.2f} → {y:.1f}" for x, y in s["points"])
            print(f"\ncost per extra person (CPU), {label}, *_{size}: {s['ms_per_person_frame']:.2f} ms per "
                  f"person-frame (people per frame → ms per frame: {pts})")
    print(f"\nJSON: {out_path}")


if __name__ == "__main__":
    main()
