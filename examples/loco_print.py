#!/usr/bin/env python3
"""gst-locomotion example in Python: run the whole chain into an appsink and print each person's
mode and gait phase per frame, read from the metas through GObject introspection
(GstLocomotion-1.0), the same as examples/loco-print.c.

    loco_print.py VIDEO CAMERA [FRAMERATE]

e.g. loco_print.py /usr/share/doc/opencv-doc/examples/data/vtest.avi \\
         examples/cameras/pets09-view001.yml 7/1

Needs python3-gi and python3-gst-1.0, and the GstLocomotion typelib where GObject
introspection finds it (installed, or GI_TYPELIB_PATH=build/gst-libs/gst/locomotion).

Copyright (C) 2026 gst-locomotion developers
SPDX-License-Identifier: LGPL-2.1-or-later
"""
import sys

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GstLocomotion", "1.0")
from gi.repository import Gst, GstLocomotion  # noqa: E402


def print_frame(frame, buf):
    """One line per person per frame: id, mode, phase, confidence, where they stand."""
    states = GstLocomotion.buffer_get_loco_state_meta(buf)
    if states is None:
        return
    tracks = GstLocomotion.buffer_get_loco_track_meta(buf)
    for i in range(states.n_states):
        s = states.get_state(i)
        line = (f"frame {frame} track {s.tracking_id} {GstLocomotion.mode_get_name(s.mode)} "
                f"phase {s.phase} state {s.state} confidence {s.confidence:.2f}")
        t = tracks.find(s.tracking_id) if tracks is not None else None
        if t is not None:
            line += f" at {t.ground_x:.2f} {t.ground_y:.2f} m, {t.speed:.2f} m/s"
        print(line)


def main(argv):
    Gst.init(None)
    if len(argv) not in (3, 4):
        print(f"usage: {argv[0]} VIDEO CAMERA [FRAMERATE]", file=sys.stderr)
        return 2
    video, camera = argv[1], argv[2]
    framerate = argv[3] if len(argv) == 4 else "0/1"
    pipeline = Gst.parse_launch(
        f'filesrc location="{video}" ! decodebin ! videoconvert ! bgsub ! '
        f'humantrack camera="{camera}" framerate={framerate} ! motionflow ! '
        "locomotiondecode ! appsink name=sink sync=false")
    sink = pipeline.get_by_name("sink")
    bus = pipeline.get_bus()
    pipeline.set_state(Gst.State.PLAYING)

    # Until the end of the stream, or an error: one that stops the pipeline before its first
    # frame (a missing model, a bad camera file) never brings EOS to the sink.
    frame = 0
    msg = None
    while not sink.get_property("eos"):
        sample = sink.emit("try-pull-sample", 100 * Gst.MSECOND)
        if sample is not None:
            print_frame(frame, sample.get_buffer())
            frame += 1
            continue
        msg = bus.pop_filtered(Gst.MessageType.ERROR)
        if msg is not None:
            break

    # The stream ended or failed: say which.
    status = 0
    if msg is None:
        msg = bus.pop_filtered(Gst.MessageType.ERROR)
    if msg is not None:
        error, debug = msg.parse_error()
        print(f"error: {error.message} ({debug or ''})", file=sys.stderr)
        status = 1
    print(f"{frame} frames", file=sys.stderr)
    pipeline.set_state(Gst.State.NULL)
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
