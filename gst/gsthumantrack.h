/* gst-locomotion: people on the ground plane of a calibrated camera
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_HUMAN_TRACK (gst_human_track_get_type ())
G_DECLARE_FINAL_TYPE (GstHumanTrack, gst_human_track, GST, HUMAN_TRACK, GstBaseTransform)

GST_ELEMENT_REGISTER_DECLARE (humantrack);

G_END_DECLS
