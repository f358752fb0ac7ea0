/* gst-locomotion: frames missing from a stream, from the buffers' timestamps.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocogap.h"

gint64
loco_frames_missing (GstClockTime previous, GstClockTime current, const GstVideoInfo *info)
{
  if (!GST_CLOCK_TIME_IS_VALID (previous) || !GST_CLOCK_TIME_IS_VALID (current) ||
      current <= previous || GST_VIDEO_INFO_FPS_N (info) <= 0 || GST_VIDEO_INFO_FPS_D (info) <= 0)
    return 0;
  /* Frame periods between the two, rounded: timestamps of a container jitter by less than
   * half a period. */
  const guint64 periods = gst_util_uint64_scale_round (current - previous,
      (guint64)GST_VIDEO_INFO_FPS_N (info), (guint64)GST_VIDEO_INFO_FPS_D (info) * GST_SECOND);
  return periods > 1 ? (gint64)periods - 1 : 0;
}
