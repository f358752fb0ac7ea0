#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Report of a soak run (bench/soak-bench.sh): the resident memory per minute of stream time and
# per minute of wall time, the speed against real time, the verdict on memory and the check of
# the JSON Lines output; the same in JSON.
#
# Verdict: the warm-up is the first WARMUP minutes of stream time (models fill, tracks come and
# go for the first time); the baseline is the median RSS of the WINDOW stream-minute samples
# right after it, the final level the median of the last WINDOW samples. Memory is flat when
# the final level is within 5 % of the baseline. Runs shorter than WARMUP + 2 x WINDOW minutes
# use WARMUP = minutes // 3 and WINDOW = max(1, (minutes - WARMUP) // 2).
# The JSON Lines file must hold one valid JSON object per frame out of the chain, frames
# 0, 1, 2, ... in order, and must have grown at every stream minute.
#
# Usage: soak-report.py SAMPLES.tsv JSONL OUT.json INPUT FRAMERATE WARMUP WINDOW
import json
import statistics
import sys

from bench_tsv import read_samples


def main():
    samples_path, jsonl_path, out_path, input_name, rate = sys.argv[1:6]
    warmup, window = int(sys.argv[6]), int(sys.argv[7])
    samples, summary = read_samples(samples_path)
    rows = [{"kind": r["kind"], "wall_s": float(r["wall_s"]), "stream_s": float(r["stream_s"]),
             "frames": int(r["frames"]), "rss_kb": int(r["rss_kb"]),
             "jsonl_bytes": int(r["jsonl_bytes"])} for r in samples]
    stream = [r for r in rows if r["kind"] == "stream"]
    wall = [r for r in rows if r["kind"] == "wall"]
    minutes = len(stream)
    if minutes < warmup + 2 * window:
        warmup = minutes // 3
        window = max(1, (minutes - warmup) // 2)

    print("Resident memory per minute of stream time (%s at %s):" % (input_name, rate))
    print("| stream min | wall s | RSS MB | x real time in that minute | JSON Lines MB |")
    print("|---|---|---|---|---|")
    prev = {"wall_s": 0.0, "stream_s": 0.0}
    for r in stream:
        dt = r["wall_s"] - prev["wall_s"]
        speed = (r["stream_s"] - prev["stream_s"]) / dt if dt > 0 else float("nan")
        r["realtime_factor"] = round(speed, 3)
        mark = " (warm-up)" if r["stream_s"] / 60 <= warmup + 1e-9 else ""
        print("| %d%s | %.1f | %.1f | %.2f | %.1f |" % (round(r["stream_s"] / 60), mark,
              r["wall_s"], r["rss_kb"] / 1024, speed, r["jsonl_bytes"] / 1048576))
        prev = r
    print()
    print("Resident memory per minute of wall time:")
    print("| wall min | stream min | RSS MB |")
    print("|---|---|---|")
    for r in wall:
        print("| %.1f | %.1f | %.1f |" % (r["wall_s"] / 60, r["stream_s"] / 60,
                                          r["rss_kb"] / 1024))
    print()

    result = {"input": input_name, "framerate": rate, "stream_minutes": minutes,
              "frames": int(summary.get("frames_out", 0)),
              "wall_s": summary.get("wall_s"), "stream_s": summary.get("stream_s"),
              "loops": int(summary.get("loops", 0)),
              # VmHWM lags the RSS a little (the kernel updates it lazily): the larger of both
              "peak_rss_mb": round(max([summary.get("vmhwm_kb", 0)] +
                                       [r["rss_kb"] for r in rows]) / 1024, 1),
              "run_status": int(summary.get("status", 1)),
              "stream_samples": stream, "wall_samples": wall}
    wall_s, stream_s = summary.get("wall_s", 0), summary.get("stream_s", 0)
    if wall_s:
        result["frames_per_s"] = round(result["frames"] / wall_s, 2)
        result["realtime_factor"] = round(stream_s / wall_s, 3)
        print("Speed: %d frames (%.1f min of stream, %d loops of the video) in %.1f min of wall "
              "time: %.1f frames/s, x%.2f real time" % (result["frames"], stream_s / 60,
              result["loops"], wall_s / 60, result["frames_per_s"], result["realtime_factor"]))

    if minutes >= 2:
        rss = [r["rss_kb"] / 1024 for r in stream]
        base = statistics.median(rss[warmup:warmup + window])
        final = statistics.median(rss[-window:])
        after = rss[warmup:]
        drift = (final - base) / base * 100
        # least-squares slope over the samples after the warm-up, MB per hour of stream
        xs = [r["stream_s"] / 3600 for r in stream[warmup:]]
        slope = 0.0
        if len(xs) >= 2:
            mx, my = statistics.mean(xs), statistics.mean(after)
            sxx = sum((x - mx) ** 2 for x in xs)
            slope = sum((x - mx) * (y - my) for x, y in zip(xs, after)) / sxx if sxx else 0.0
        flat = abs(drift) <= 5.0
        result.update({"warmup_min": warmup, "window_min": window,
                       "baseline_rss_mb": round(base, 1), "final_rss_mb": round(final, 1),
                       "drift_percent": round(drift, 2),
                       "after_warmup_min_mb": round(min(after), 1),
                       "after_warmup_max_mb": round(max(after), 1),
                       "slope_mb_per_stream_hour": round(slope, 2), "flat": flat})
        print("RSS: baseline (median of stream minutes %d-%d) %.1f MB, final (median of the last "
              "%d) %.1f MB: %+.2f %%; after the warm-up %.1f-%.1f MB, slope %+.2f MB per hour "
              "of stream; peak %.1f MB" % (warmup + 1, warmup + window, base, window, final,
              drift, min(after), max(after), slope, result["peak_rss_mb"]))
        print("Verdict: RSS %s (|%+.2f %%| %s 5 %%)" % ("FLAT" if flat else "NOT FLAT", drift,
              "<=" if flat else ">"))
    else:
        result["flat"] = None
        print("Verdict: too short for a verdict (%d stream minutes; at least 2 needed)" % minutes)

    # The JSON Lines output: one valid object per frame, in order, growing all along.
    lines = invalid = out_of_order = 0
    first_bad = None
    try:
        with open(jsonl_path, "rb") as f:
            for raw in f:
                try:
                    rec = json.loads(raw)
                    if rec.get("frame") != lines:
                        out_of_order += 1
                        first_bad = first_bad or "line %d: frame %r" % (lines + 1, rec.get("frame"))
                except (ValueError, AttributeError) as e:
                    invalid += 1
                    first_bad = first_bad or "line %d: %s" % (lines + 1, e)
                lines += 1
    except OSError as e:
        first_bad = str(e)
    sizes = [r["jsonl_bytes"] for r in stream]
    grows = all(b > a for a, b in zip(sizes, sizes[1:])) and (not sizes or sizes[0] > 0)
    ok = (invalid == 0 and out_of_order == 0 and lines == result["frames"] and grows
          and first_bad is None)
    result["jsonl"] = {"lines": lines, "invalid": invalid, "out_of_order": out_of_order,
                       "bytes": sizes[-1] if sizes else None, "grows_every_minute": grows,
                       "ok": ok, "first_problem": first_bad}
    print("JSON Lines: %d lines for %d frames, %d invalid, %d out of order, %s every minute, "
          "%.1f MB: %s%s" % (lines, result["frames"], invalid, out_of_order,
          "grew" if grows else "did NOT grow", (sizes[-1] if sizes else 0) / 1048576,
          "OK" if ok else "BAD", "" if first_bad is None else " (" + first_bad + ")"))
    with open(out_path, "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    return 0 if ok and result["run_status"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
