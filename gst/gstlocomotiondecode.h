/* gst-locomotion: walk, run or stand, gait phase and 3D pose of each tracked person
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_LOCOMOTION_DECODE (gst_locomotion_decode_get_type ())
G_DECLARE_FINAL_TYPE (
    GstLocomotionDecode, gst_locomotion_decode, GST, LOCOMOTION_DECODE, GstElement)

GST_ELEMENT_REGISTER_DECLARE (locomotiondecode);

G_END_DECLS
