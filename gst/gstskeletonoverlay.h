/* gst-locomotion: draws tracked people, their gait state and decoded pose on the video
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_SKELETON_OVERLAY (gst_skeleton_overlay_get_type ())
G_DECLARE_FINAL_TYPE (
    GstSkeletonOverlay, gst_skeleton_overlay, GST, SKELETON_OVERLAY, GstVideoFilter)

#define GST_TYPE_SKELETON_OVERLAY_VIEW (gst_skeleton_overlay_view_get_type ())
GType gst_skeleton_overlay_view_get_type (void);

GST_ELEMENT_REGISTER_DECLARE (skeletonoverlay);

G_END_DECLS
