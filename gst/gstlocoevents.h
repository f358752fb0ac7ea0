/* gst-locomotion: the upstream event by which humantrack tells bgsub where people stand.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>
#include <opencv2/core.hpp>

#include <vector>

/* Name of the custom upstream event's structure. */
#define LOCO_HOLD_REGIONS_EVENT "locomotion-hold-regions"

/* An upstream event listing frame-pixel rectangles (of a frame_width × frame_height frame) in
 * which the background model must not learn: the people being tracked. */
GstEvent *loco_hold_regions_event_new (
    const std::vector<cv::Rect> &regions, int frame_width, int frame_height);

/* Reads such an event; FALSE for any other event. */
gboolean loco_hold_regions_event_parse (
    GstEvent *event, std::vector<cv::Rect> &regions, int &frame_width, int &frame_height);
