/* gst-locomotion: frames missing from a stream, from the buffers' timestamps.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/video/video.h>

/* Frames of the caps' rate that were due between two buffers and never came (a live source
 * that fell behind, or an element upstream that answered QoS by dropping them): 0 for
 * consecutive frames, and when either timestamp or the rate (0/1: variable) is unknown. Time
 * running backwards is 0 too (a new segment numbers frames afresh). */
gint64 loco_frames_missing (GstClockTime previous, GstClockTime current, const GstVideoInfo *info);
