/* gst-locomotion metadata library: optical flow of each tracked person (motionflow).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocoflowmeta.h"
#include "gstlocometa-private.h"

#include <string.h>

GType
gst_loco_flow_meta_api_get_type (void)
{
  static GType type = 0;
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, loco_meta_api_register ("GstLocoFlowMetaAPI"));
  return type;
}

static gboolean
loco_flow_meta_init (GstMeta *meta, gpointer params, GstBuffer *buffer)
{
  GstLocoFlowMeta *m = (GstLocoFlowMeta *)meta;
  (void)params;
  (void)buffer;
  m->n_fields = 0;
  m->fields = NULL;
  m->data = NULL;
  m->vector_scale_x = m->vector_scale_y = 1.0f;
  return TRUE;
}

static void
loco_flow_meta_free (GstMeta *meta, GstBuffer *buffer)
{
  GstLocoFlowMeta *m = (GstLocoFlowMeta *)meta;
  (void)buffer;
  g_free (m->fields);
  m->fields = NULL;
  gst_clear_buffer (&m->data);
}

static gboolean
loco_flow_meta_transform (
    GstBuffer *dest, GstMeta *meta, GstBuffer *buffer, GQuark type, gpointer data)
{
  GstLocoFlowMeta *src = (GstLocoFlowMeta *)meta;
  GstLocoFlowMeta *dst;
  gdouble sx = 1.0, sy = 1.0;
  guint i;
  (void)buffer;

  if (!GST_META_TRANSFORM_IS_COPY (type) && !loco_meta_scale_factors (type, data, &sx, &sy))
    return FALSE;
  dst = gst_buffer_add_loco_flow_meta (dest, src->fields, src->n_fields, src->data);
  if (!dst)
    return FALSE;
  /* The vectors stay shared; the scale of their units follows the frame. */
  dst->vector_scale_x = (gfloat)(src->vector_scale_x * sx);
  dst->vector_scale_y = (gfloat)(src->vector_scale_y * sy);
  for (i = 0; i < dst->n_fields; i++) {
    GstLocoFlowField *f = &dst->fields[i];
    f->x *= sx;
    f->step_x *= sx;
    f->y *= sy;
    f->step_y *= sy;
  }
  return TRUE;
}

const GstMetaInfo *
gst_loco_flow_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **)&info)) {
    const GstMetaInfo *mi =
        gst_meta_register (GST_LOCO_FLOW_META_API_TYPE, "GstLocoFlowMeta", sizeof (GstLocoFlowMeta),
            loco_flow_meta_init, loco_flow_meta_free, loco_flow_meta_transform);
    g_once_init_leave ((GstMetaInfo **)&info, (GstMetaInfo *)mi);
  }
  return info;
}

gsize
gst_loco_flow_field_data_size (guint cols, guint rows)
{
  const gsize n = (gsize)cols * rows;
  /* Vectors, then validity bytes padded so that the next field's floats stay aligned. */
  return n * 2 * sizeof (gfloat) + ((n + 7) & ~(gsize)7);
}

/**
 * gst_buffer_add_loco_flow_meta: (skip)
 *
 * Attaches the meta (from C: bindings read the metas, the elements add them).
 *
 * Returns: (transfer none): the meta added to the buffer
 */
GstLocoFlowMeta *
gst_buffer_add_loco_flow_meta (
    GstBuffer *buffer, const GstLocoFlowField *fields, guint n_fields, GstBuffer *data)
{
  GstLocoFlowMeta *m;
  gsize size;
  guint i;

  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  g_return_val_if_fail (n_fields == 0 || fields != NULL, NULL);
  g_return_val_if_fail (n_fields == 0 || GST_IS_BUFFER (data), NULL);

  size = data ? gst_buffer_get_size (data) : 0;
  for (i = 0; i < n_fields; i++) {
    const gsize n = (gsize)fields[i].cols * fields[i].rows;
    g_return_val_if_fail (fields[i].vectors_offset + n * 2 * sizeof (gfloat) <= size, NULL);
    g_return_val_if_fail (fields[i].valid_offset + n <= size, NULL);
  }

  m = (GstLocoFlowMeta *)gst_buffer_add_meta (buffer, GST_LOCO_FLOW_META_INFO, NULL);
  if (!m)
    return NULL;
  m->fields = n_fields ? g_memdup2 (fields, sizeof (GstLocoFlowField) * n_fields) : NULL;
  m->n_fields = n_fields;
  m->data = data ? gst_buffer_ref (data) : NULL;
  return m;
}

const GstLocoFlowField *
gst_loco_flow_meta_find (const GstLocoFlowMeta *meta, guint tracking_id)
{
  guint i;
  g_return_val_if_fail (meta != NULL, NULL);
  for (i = 0; i < meta->n_fields; i++)
    if (meta->fields[i].tracking_id == tracking_id)
      return &meta->fields[i];
  return NULL;
}

gboolean
gst_loco_flow_field_get_vector (const GstLocoFlowMeta *meta, const GstLocoFlowField *field,
    const guint8 *data, guint col, guint row, gfloat *dx, gfloat *dy)
{
  gsize i;
  gfloat v[2];

  g_return_val_if_fail (meta != NULL && field != NULL && data != NULL, FALSE);
  g_return_val_if_fail (col < field->cols && row < field->rows, FALSE);
  i = (gsize)row * field->cols + col;
  memcpy (v, data + field->vectors_offset + i * 2 * sizeof (gfloat), sizeof (v));
  if (dx)
    *dx = v[0] * meta->vector_scale_x;
  if (dy)
    *dy = v[1] * meta->vector_scale_y;
  return data[field->valid_offset + i] != 0;
}
