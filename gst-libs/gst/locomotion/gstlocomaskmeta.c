/* gst-locomotion metadata library: the foreground mask of bgsub.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocomaskmeta.h"
#include "gstlocometa-private.h"

#include <math.h>
#include <string.h>

GType
gst_loco_mask_meta_api_get_type (void)
{
  static GType type = 0;
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, loco_meta_api_register ("GstLocoMaskMetaAPI"));
  return type;
}

static gboolean
loco_mask_meta_init (GstMeta *meta, gpointer params, GstBuffer *buffer)
{
  GstLocoMaskMeta *m = (GstLocoMaskMeta *)meta;
  (void)params;
  (void)buffer;
  m->mask = NULL;
  m->mask_width = m->mask_height = m->mask_stride = 0;
  m->frame_width = m->frame_height = 0;
  m->n_blobs = 0;
  m->blobs = NULL;
  return TRUE;
}

static void
loco_mask_meta_free (GstMeta *meta, GstBuffer *buffer)
{
  GstLocoMaskMeta *m = (GstLocoMaskMeta *)meta;
  (void)buffer;
  gst_clear_buffer (&m->mask);
  g_free (m->blobs);
  m->blobs = NULL;
}

static gboolean
loco_mask_meta_transform (
    GstBuffer *dest, GstMeta *meta, GstBuffer *buffer, GQuark type, gpointer data)
{
  GstLocoMaskMeta *src = (GstLocoMaskMeta *)meta;
  GstLocoMaskMeta *dst;
  gdouble sx = 1.0, sy = 1.0;
  guint i;
  (void)buffer;

  if (!GST_META_TRANSFORM_IS_COPY (type) && !loco_meta_scale_factors (type, data, &sx, &sy))
    return FALSE;

  dst = gst_buffer_add_loco_mask_meta (dest, src->mask, src->mask_width, src->mask_height,
      src->mask_stride, (guint)lround (src->frame_width * sx),
      (guint)lround (src->frame_height * sy));
  if (!dst)
    return FALSE;
  gst_loco_mask_meta_set_blobs (dst, src->blobs, src->n_blobs);
  if (sx != 1.0 || sy != 1.0) {
    for (i = 0; i < dst->n_blobs; i++) {
      GstLocoBlob *b = &dst->blobs[i];
      b->x = (gint)lround (b->x * sx);
      b->y = (gint)lround (b->y * sy);
      b->width = (gint)lround (b->width * sx);
      b->height = (gint)lround (b->height * sy);
      b->area = (guint)lround (b->area * sx * sy);
      b->cx = (gfloat)(b->cx * sx);
      b->cy = (gfloat)(b->cy * sy);
    }
  }
  return TRUE;
}

const GstMetaInfo *
gst_loco_mask_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **)&info)) {
    const GstMetaInfo *mi =
        gst_meta_register (GST_LOCO_MASK_META_API_TYPE, "GstLocoMaskMeta", sizeof (GstLocoMaskMeta),
            loco_mask_meta_init, loco_mask_meta_free, loco_mask_meta_transform);
    g_once_init_leave ((GstMetaInfo **)&info, (GstMetaInfo *)mi);
  }
  return info;
}

/**
 * gst_buffer_add_loco_mask_meta: (skip)
 *
 * Attaches the meta (from C: bindings read the metas, the elements add them).
 *
 * Returns: (transfer none): the meta added to the buffer
 */
GstLocoMaskMeta *
gst_buffer_add_loco_mask_meta (GstBuffer *buffer, GstBuffer *mask, guint mask_width,
    guint mask_height, guint mask_stride, guint frame_width, guint frame_height)
{
  GstLocoMaskMeta *m;

  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  g_return_val_if_fail (GST_IS_BUFFER (mask), NULL);
  g_return_val_if_fail (mask_stride >= mask_width, NULL);
  g_return_val_if_fail (gst_buffer_get_size (mask) >= (gsize)mask_stride * mask_height, NULL);

  m = (GstLocoMaskMeta *)gst_buffer_add_meta (buffer, GST_LOCO_MASK_META_INFO, NULL);
  if (!m)
    return NULL;
  m->mask = gst_buffer_ref (mask);
  m->mask_width = mask_width;
  m->mask_height = mask_height;
  m->mask_stride = mask_stride;
  m->frame_width = frame_width;
  m->frame_height = frame_height;
  return m;
}

void
gst_loco_mask_meta_set_blobs (GstLocoMaskMeta *meta, const GstLocoBlob *blobs, guint n_blobs)
{
  g_return_if_fail (meta != NULL);
  g_return_if_fail (n_blobs == 0 || blobs != NULL);
  g_free (meta->blobs);
  meta->blobs = n_blobs ? g_memdup2 (blobs, sizeof (GstLocoBlob) * n_blobs) : NULL;
  meta->n_blobs = n_blobs;
}

gboolean
gst_loco_mask_meta_get_scale (const GstLocoMaskMeta *meta, gdouble *scale_x, gdouble *scale_y)
{
  gboolean ok;

  g_return_val_if_fail (meta != NULL, FALSE);
  ok = meta->frame_width > 0 && meta->frame_height > 0 && meta->mask_width > 0 &&
       meta->mask_height > 0;
  if (scale_x)
    *scale_x = ok ? (gdouble)meta->mask_width / meta->frame_width : 1.0;
  if (scale_y)
    *scale_y = ok ? (gdouble)meta->mask_height / meta->frame_height : 1.0;
  return ok;
}

guint8
gst_loco_mask_meta_value_at (const GstLocoMaskMeta *meta, const guint8 *mask_data, gint x, gint y)
{
  guint mx, my;

  g_return_val_if_fail (meta != NULL && mask_data != NULL, 0);
  if (x < 0 || y < 0 || (guint)x >= meta->frame_width || (guint)y >= meta->frame_height)
    return 0;
  mx = (guint)((guint64)x * meta->mask_width / meta->frame_width);
  my = (guint)((guint64)y * meta->mask_height / meta->frame_height);
  return mask_data[(gsize)my * meta->mask_stride + mx];
}
