/* gst-locomotion: optical flow of each tracked person
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_MOTION_FLOW (gst_motion_flow_get_type ())
G_DECLARE_FINAL_TYPE (GstMotionFlow, gst_motion_flow, GST, MOTION_FLOW, GstVideoFilter)

#define GST_TYPE_MOTION_FLOW_METHOD (gst_motion_flow_method_get_type ())
GType gst_motion_flow_method_get_type (void);
#define GST_TYPE_MOTION_FLOW_SEARCH (gst_motion_flow_search_get_type ())
GType gst_motion_flow_search_get_type (void);

GST_ELEMENT_REGISTER_DECLARE (motionflow);

G_END_DECLS
