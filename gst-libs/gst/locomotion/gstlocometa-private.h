/* gst-locomotion metadata library: what the metas share.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/video/video.h>

G_BEGIN_DECLS

/* Registers a meta API carrying pixel coordinates: tagged "video" and "size" so that
 * videoconvert/videoscale hand it to the transform with the SCALE type. */
GType loco_meta_api_register (const gchar *api_name);

/* When type/data describe a video SCALE transform, the horizontal and vertical factors from the
 * input frame to the output frame; FALSE for any other transform. */
gboolean loco_meta_scale_factors (GQuark type, gpointer data, gdouble *sx, gdouble *sy);

G_END_DECLS
