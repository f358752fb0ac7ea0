#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Docs that run: every gst-launch-1.0 line of README.md and of the elements' documentation
(the `## Example launch line` blocks of the SECTION doc comments in gst/*.cpp) runs on a short
input and writes what it says it writes.

Substitutions, so that a line runs in seconds and writes nothing outside a temporary folder:
vtest.avi (any documented path to it) -> its first 40 frames, re-encoded; `scene/` -> a small
rendered scene of tests/scenes; display sinks -> fakesink; every line runs in the temporary
folder, so relative outputs (filesink, json-location, bvh-location) land there, and absolute
output paths are moved there. `examples/` is the source tree's.

Usage: test-launch-lines.py SOURCE_DIR LOCOMOTION_SCENE WORK_DIR
"""
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys

VTEST = "/usr/share/doc/opencv-doc/examples/data/vtest.avi"
VTEST_FRAMES = 40
SCENE = "tests/scenes/crossing_small.json"
DISPLAY_SINKS = ("autovideosink", "xvimagesink", "ximagesink", "glimagesink", "waylandsink",
                 "autoaudiosink", "fpsdisplaysink")
# Properties whose value is a file the pipeline writes.
OUTPUTS = ("location", "json-location", "offline-json-location", "bvh-location")
FILE_SINKS = ("filesink", "multifilesink", "splitmuxsink")
ELEMENT_SOURCES = ("gstbgsub.cpp", "gsthumantrack.cpp", "gstmotionflow.cpp",
                   "gstlocomotiondecode.cpp", "gstskeletonoverlay.cpp")


def join_continued(lines):
    """Joins shell lines ending in a backslash; yields (first line number, command)."""
    command, start = "", 0
    for number, line in lines:
        if not command:
            start = number
        stripped = line.rstrip()
        if stripped.endswith("\\"):
            command += stripped[:-1].strip() + " "
            continue
        command += stripped.strip()
        yield start, command
        command = ""
    if command:
        yield start, command


def readme_lines(path):
    """gst-launch-1.0 commands of the README's sh code blocks."""
    found, block, in_sh = [], [], False
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            if line.startswith("```"):
                if in_sh:
                    for start, cmd in join_continued(block):
                        if cmd.startswith("gst-launch-1.0"):
                            found.append((f"README.md:{start}", cmd))
                in_sh, block = line.strip() in ("```sh", "```bash", "```shell"), []
            elif in_sh:
                block.append((number, line))
    return found


def doc_lines(path):
    """gst-launch-1.0 commands of the |[ ... ]| blocks of a file's SECTION doc comment."""
    text = open(path, encoding="utf-8").read()
    section = re.search(r"/\*\*\s*\n\s*\* SECTION:.*?\*/", text, re.S)
    if not section:
        return []
    offset = text[: section.start()].count("\n")
    found, block, inside = [], [], False
    for i, raw in enumerate(section.group(0).split("\n")):
        line = re.sub(r"^\s*\* ?", "", raw)
        if line.startswith("|["):
            inside, block = True, []
        elif line.startswith("]|"):
            inside = False
            for start, cmd in join_continued(block):
                if cmd.startswith("gst-launch-1.0"):
                    found.append((f"gst/{os.path.basename(path)}:{start}", cmd))
        elif inside:
            block.append((offset + i + 1, line))
    return found


def substitute(cmd, work):
    """The command's arguments, made to run on the short inputs inside WORK, and the files it
    writes."""
    args = shlex.split(cmd)
    outputs, element = [], None
    for i, arg in enumerate(args):
        if arg in DISPLAY_SINKS:
            args[i] = element = "fakesink"
            continue
        key, sep, value = arg.partition("=")
        if not sep:
            if arg != "!" and not arg.startswith("-"):
                element = arg
            continue
        if value == VTEST or os.path.basename(value) == "vtest.avi":
            args[i] = f"{key}={os.path.join(work, 'vtest.avi')}"
        elif key in OUTPUTS and (key != "location" or element in FILE_SINKS):
            # Relative outputs land in WORK (the line runs there); absolute ones are moved there.
            target = os.path.join(work, value if not os.path.isabs(value)
                                  else os.path.basename(value))
            args[i] = f"{key}={target}"
            outputs.append(target)
    return args, outputs


def main():
    source, scene_tool, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ, GST_DEBUG_NO_COLOR="1")

    lines = readme_lines(os.path.join(source, "README.md"))
    per_element = {}
    for name in ELEMENT_SOURCES:
        found = doc_lines(os.path.join(source, "gst", name))
        per_element[name] = len(found)
        lines += found
    missing = [n for n, count in per_element.items() if count == 0]
    if missing:
        print(f"FAIL: no gst-launch-1.0 line in the documentation of {', '.join(missing)}")
        return 1
    if len(lines) < 2 * len(ELEMENT_SOURCES):
        print(f"FAIL: only {len(lines)} gst-launch-1.0 lines found in README.md and gst/")
        return 1

    # The short inputs: the first seconds of vtest.avi, a small rendered scene.
    if not os.path.exists(VTEST):
        print(f"FAIL: {VTEST} is missing (Debian's opencv-doc package)")
        return 1
    subprocess.run(["gst-launch-1.0", "-q", "filesrc", f"location={VTEST}", "!", "decodebin",
                    "!", "identity", f"eos-after={VTEST_FRAMES}", "!", "videoconvert", "!",
                    "jpegenc", "!", "avimux", "!", "filesink",
                    f"location={os.path.join(work, 'vtest.avi')}"], check=True, env=env)
    subprocess.run([scene_tool, "render", os.path.join(source, SCENE), "-o",
                    os.path.join(work, "scene")], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    os.symlink(os.path.join(source, "examples"), os.path.join(work, "examples"))

    failures = 0
    for where, cmd in lines:
        args, outputs = substitute(cmd, work)
        for out in outputs:
            for old in glob.glob(out.replace("%u", "*")):
                os.remove(old)
        try:
            run = subprocess.run(args, cwd=work, env=env, capture_output=True, text=True,
                                 timeout=240)
            status, log = run.returncode, run.stdout + run.stderr
        except subprocess.TimeoutExpired:
            status, log = "timeout", ""
        problems = []
        if status != 0:
            problems.append(f"exit status {status}")
        if re.search(r"ERROR|CRITICAL", log):
            problems.append("errors in its output")
        if "Got EOS from element" not in log:
            problems.append("the stream did not reach its end")
        # With -m the bus messages are printed: humantrack's people must be there.
        if "-m" in args and "humantrack" in args and "track-started" not in log:
            problems.append("no track-started message")
        for out in outputs:
            written = [p for p in glob.glob(out.replace("%u", "*")) if os.path.getsize(p) > 0]
            if not written:
                problems.append(f"wrote no {os.path.basename(out)}")
        if problems:
            failures += 1
            print(f"FAIL {where}: {'; '.join(problems)}\n  {cmd}\n  ran: {shlex.join(args)}")
            print("\n".join("    " + l for l in log.splitlines()[-15:]))
        else:
            what = ", ".join(os.path.basename(o) for o in outputs)
            tracks = log.count("track-started")
            print(f"ok   {where}: reached EOS" + (f", wrote {what}" if what else "")
                  + (f", {tracks} track-started messages" if tracks else ""))
    print(f"{len(lines) - failures} of {len(lines)} documented gst-launch-1.0 lines ran "
          f"({len(lines) - sum(per_element.values())} from README.md, "
          f"{sum(per_element.values())} from the elements' docs)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
