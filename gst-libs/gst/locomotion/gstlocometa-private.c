/* gst-locomotion metadata library: what the metas share.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocometa-private.h"

GType
loco_meta_api_register (const gchar *api_name)
{
  static const gchar *tags[] = { GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_SIZE_STR, NULL };
  return gst_meta_api_type_register (api_name, tags);
}

gboolean
loco_meta_scale_factors (GQuark type, gpointer data, gdouble *sx, gdouble *sy)
{
  GstVideoMetaTransform *trans;
  gint in_w, in_h;

  if (!GST_VIDEO_META_TRANSFORM_IS_SCALE (type) || data == NULL)
    return FALSE;
  trans = (GstVideoMetaTransform *)data;
  in_w = GST_VIDEO_INFO_WIDTH (trans->in_info);
  in_h = GST_VIDEO_INFO_HEIGHT (trans->in_info);
  if (in_w <= 0 || in_h <= 0)
    return FALSE;
  *sx = (gdouble)GST_VIDEO_INFO_WIDTH (trans->out_info) / in_w;
  *sy = (gdouble)GST_VIDEO_INFO_HEIGHT (trans->out_info) / in_h;
  return TRUE;
}
