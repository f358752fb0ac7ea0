#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Report of a crowd run (bench/crowd-bench.sh): per-frame time of the chain (median, p95, max,
# per element; wall and CPU time), whether it stalled, the people tracked per frame against the truth's count, and
# the peak resident memory; the same in JSON.
#
# Stalled: the run did not reach EOS (an error, or the watchdog of locomotion-crowd), or a
# frame's push through the chain took longer than STALL_MS of wall time with at least a quarter
# of that in CPU time (a frame the machine held up, the process not being scheduled, is listed
# as descheduled instead).
# People: the truth's count per frame is the people in the picture (visible > 0) and those at
# least half seen (visible >= 0.5); tracked is humantrack's confirmed tracks measured in that
# frame (lost ones, whose box is a prediction, apart), decoded the states locomotiondecode gave
# it, blobs the foreground regions bgsub found. Frames of the first second are left out of the
# people figures (the background model and the tracks' confirmation start up).
#
# Usage: crowd-report.py TIMES.tsv TRUTH.jsonl OUT.json SCENE FPS STALL_MS
import json
import math
import statistics
import sys

from bench_tsv import read_samples


def pct(values, p):
    s = sorted(values)
    if not s:
        return float("nan")
    k = (len(s) - 1) * p / 100
    lo, hi = math.floor(k), math.ceil(k)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


def stats(values):
    return {"median": round(statistics.median(values), 2), "p95": round(pct(values, 95), 2),
            "max": round(max(values), 2), "mean": round(statistics.mean(values), 2)}


def main():
    times_path, truth_path, out_path, scene = sys.argv[1:5]
    fps, stall_ms = float(sys.argv[5]), float(sys.argv[6])
    samples, summary = read_samples(times_path)
    rows = [{k: float(v) for k, v in r.items()} for r in samples]
    in_view, half_seen = [], []
    with open(truth_path) as f:
        for line in f:
            if line.strip():
                tracks = json.loads(line).get("tracks", [])
                in_view.append(sum(1 for t in tracks if t.get("visible", 1.0) > 0))
                half_seen.append(sum(1 for t in tracks if t.get("visible", 1.0) >= 0.5))

    result = {"scene": scene, "frames_in": int(summary.get("frames_in", 0)),
              "frames_out": int(summary.get("frames_out", 0)),
              "truth_frames": len(in_view), "wall_s": summary.get("wall_s"),
              "eos_flush_ms": summary.get("eos_flush_ms"),
              "peak_rss_mb": round(summary.get("vmhwm_kb", 0) / 1024, 1),
              "run_status": int(summary.get("status", 1)), "stall_bound_ms": stall_ms}
    chain = [r["chain_ms"] for r in rows if r["chain_ms"] >= 0]
    chain_cpu = [r["chain_cpu_ms"] for r in rows if r["chain_cpu_ms"] >= 0]
    reached_eos = result["run_status"] == 0 and result["frames_out"] == result["frames_in"] \
        == len(in_view)
    if chain:
        for part in ("chain", "source", "bgsub", "humantrack", "motionflow", "decode"):
            for key in (part + "_ms", part + "_cpu_ms"):
                vals = [r[key] for r in rows if r[key] >= 0]
                if vals:
                    result[key] = stats(vals)
        slowest = max(range(len(rows)), key=lambda i: rows[i]["chain_ms"])
        result["slowest_frame"] = slowest
        # A frame over the bound whose CPU time is under a quarter of its wall time was held up
        # by the machine (the process not scheduled), not by the chain: listed, not a stall.
        slow = [(i, r["chain_ms"], r["chain_cpu_ms"]) for i, r in enumerate(rows)
                if r["chain_ms"] > stall_ms]
        result["frames_over_stall_bound"] = [
            {"frame": i, "wall_ms": w, "cpu_ms": c, "descheduled": c < w / 4} for i, w, c in slow]
        result["stalled_frames"] = sum(1 for i, w, c in slow if c >= w / 4)
        result["frames_per_s"] = round(1000 * len(chain) / sum(chain), 2)
        result["realtime_factor"] = round(result["frames_per_s"] / fps, 3)
        result["cpu_frames_per_s"] = round(1000 * len(chain_cpu) / sum(chain_cpu), 2)
    stalled = not reached_eos or not chain or result["stalled_frames"] > 0
    result["reached_eos"] = reached_eos
    result["stalled"] = stalled

    skip = int(round(fps))
    n = min(len(rows), len(in_view))
    frames = [i for i in range(skip, n) if rows[i]["confirmed"] >= 0]
    if frames:
        conf = [rows[i]["confirmed"] for i in frames]
        lost = [rows[i]["lost"] for i in frames]
        states = [rows[i]["states"] for i in frames]
        truth = [in_view[i] for i in frames]
        half = [half_seen[i] for i in frames]
        result["people"] = {
            "frames": len(frames), "first_frame": skip,
            "truth_in_view": {"min": min(truth), "median": statistics.median(truth),
                              "max": max(truth)},
            "truth_half_seen": {"min": min(half), "median": statistics.median(half),
                                "max": max(half)},
            "tracked": {"min": int(min(conf)), "median": statistics.median(conf),
                        "max": int(max(conf)), "mean": round(statistics.mean(conf), 2)},
            "lost": {"median": statistics.median(lost), "max": int(max(lost))},
            "tentative": {"median": statistics.median([rows[i]["tentative"] for i in frames])},
            "blobs": {"median": statistics.median([rows[i]["blobs"] for i in frames])},
            "decoded": {"median": statistics.median(states), "max": int(max(states))},
            "tracked_over_truth": round(sum(conf) / sum(truth), 3),
            "decoded_over_truth": round(sum(states) / sum(truth), 3),
            "frames_all_tracked": sum(1 for c, t in zip(conf, truth) if c >= t),
        }

    print("Crowd %s: %d frames in, %d out, %d in the truth, %.1f s wall" % (
        scene, result["frames_in"], result["frames_out"], len(in_view),
        result["wall_s"] or 0))
    if chain:
        c, u = result["chain_ms"], result["chain_cpu_ms"]
        print("Per-frame time of the chain (ms): wall median %.1f, p95 %.1f, max %.1f (frame %d), "
              "mean %.1f: %.2f frames/s, x%.2f real time; CPU median %.1f, p95 %.1f, max %.1f "
              "(%.2f frames/s of CPU)" % (c["median"], c["p95"], c["max"],
              result["slowest_frame"], c["mean"], result["frames_per_s"],
              result["realtime_factor"], u["median"], u["p95"], u["max"],
              result["cpu_frames_per_s"]))
        print("| per frame | wall median ms | p95 | max | CPU median ms | p95 | max |")
        print("|---|---|---|---|---|---|---|")
        names = {"source_ms": "source (jpegdec + videoconvert)", "bgsub_ms": "bgsub",
                 "humantrack_ms": "humantrack", "motionflow_ms": "motionflow",
                 "decode_ms": "locomotiondecode + skeletonoverlay"}
        names["chain_ms"] = "**whole chain** (bgsub ... skeletonoverlay)"
        for key, name in names.items():
            if key in result:
                s, t = result[key], result[key.replace("_ms", "_cpu_ms")]
                print("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |" % (
                    name, s["median"], s["p95"], s["max"], t["median"], t["p95"], t["max"]))
        print("EOS flush (held frames decided and drawn at the end): %.0f ms" %
              (result["eos_flush_ms"] or -1))
    over = result.get("frames_over_stall_bound", [])
    print("Stall: %s (EOS %s; %d frames over %.0f ms%s%s)" % (
        "STALLED" if stalled else "none", "reached" if reached_eos else "NOT reached",
        len(over), stall_ms, "".join(
            "; frame %d %.0f ms, CPU %.0f ms%s" % (o["frame"], o["wall_ms"], o["cpu_ms"],
            ": descheduled, not a stall" if o["descheduled"] else "") for o in over[:5]),
        "; ..." if len(over) > 5 else ""))
    if "people" in result:
        p = result["people"]
        print("People per frame (frames %d-%d): truth in view %d-%d (median %g; at least half "
              "seen: median %g), tracked (confirmed, measured) median %g (%d-%d), mean %.1f = "
              "%.0f %% of the truth; lost median %g, tentative median %g; decoded median %g; %d of %d "
              "frames with everyone tracked; bgsub's blobs median %g" % (
                  skip, n - 1, p["truth_in_view"]["min"], p["truth_in_view"]["max"],
                  p["truth_in_view"]["median"], p["truth_half_seen"]["median"],
                  p["tracked"]["median"], p["tracked"]["min"], p["tracked"]["max"],
                  p["tracked"]["mean"], 100 * p["tracked_over_truth"], p["lost"]["median"],
                  p["tentative"]["median"], p["decoded"]["median"],
                  p["frames_all_tracked"], p["frames"], p["blobs"]["median"]))
    print("Peak resident memory: %.1f MB" % result["peak_rss_mb"])
    with open(out_path, "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    return 0 if reached_eos else 1


if __name__ == "__main__":
    sys.exit(main())
