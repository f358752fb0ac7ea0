/* gst-locomotion: statistical background subtraction
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_BG_SUB (gst_bg_sub_get_type ())
G_DECLARE_FINAL_TYPE (GstBgSub, gst_bg_sub, GST, BG_SUB, GstVideoFilter)

#define GST_TYPE_BG_SUB_METHOD (gst_bg_sub_method_get_type ())
GType gst_bg_sub_method_get_type (void);

GST_ELEMENT_REGISTER_DECLARE (bgsub);

G_END_DECLS
