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

/**
 * gst_buffer_get_loco_flow_meta:
 * @buffer: a buffer
 *
 * The flow motionflow attached to @buffer (a macro in C, a function for bindings).
 *
 * Returns: (transfer none) (nullable): the meta, or %NULL
 */
GstLocoFlowMeta *(gst_buffer_get_loco_flow_meta)(GstBuffer *buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (GstLocoFlowMeta *)gst_buffer_get_meta (buffer, GST_LOCO_FLOW_META_API_TYPE);
}

G_DEFINE_BOXED_TYPE (
    GstLocoFlowField, gst_loco_flow_field, gst_loco_flow_field_copy, gst_loco_flow_field_free)

/**
 * gst_loco_flow_field_copy:
 * @field: a flow field
 *
 * Returns: (transfer full): a copy of @field, to free with gst_loco_flow_field_free()
 */
GstLocoFlowField *
gst_loco_flow_field_copy (const GstLocoFlowField *field)
{
  g_return_val_if_fail (field != NULL, NULL);
  return g_memdup2 (field, sizeof (GstLocoFlowField));
}

/**
 * gst_loco_flow_field_free:
 * @field: (transfer full): a field from gst_loco_flow_field_copy()
 */
void
gst_loco_flow_field_free (GstLocoFlowField *field)
{
  g_free (field);
}

/**
 * gst_loco_flow_meta_get_field:
 * @meta: a flow meta
 * @index: 0 to @n_fields - 1
 *
 * The array @fields for bindings, one element at a time: a field's track, grid origin, steps and
 * size (@cols × @rows), the ranges of gst_loco_flow_meta_get_vector()'s @col and @row.
 *
 * Returns: (transfer full) (nullable): a copy of the @index-th field, or %NULL past the end
 */
GstLocoFlowField *
gst_loco_flow_meta_get_field (const GstLocoFlowMeta *meta, guint index)
{
  g_return_val_if_fail (meta != NULL, NULL);
  if (index >= meta->n_fields)
    return NULL;
  return gst_loco_flow_field_copy (&meta->fields[index]);
}

/* Whether the vectors and validity of a field of `size` data bytes lie within them. Written as
 * subtractions so that no offset can wrap a sum around. */
static gboolean
loco_flow_field_fits (const GstLocoFlowField *f, gsize size)
{
  const gsize n = (gsize)f->cols * f->rows;
  if (f->rows != 0 && n / f->rows != f->cols)
    return FALSE;
  return n <= size / (2 * sizeof (gfloat)) && f->vectors_offset <= size &&
         n * 2 * sizeof (gfloat) <= size - f->vectors_offset && f->valid_offset <= size &&
         n <= size - f->valid_offset;
}

/**
 * gst_loco_flow_meta_get_vector_mapped: (skip)
 * @meta: a flow meta
 * @map: @meta's @data mapped for reading
 * @index: which field, 0 to @n_fields - 1
 * @col: sample column, 0 to the field's @cols - 1
 * @row: sample row, 0 to the field's @rows - 1
 * @dx: (out) (optional): motion along x from the previous frame to this one, pixels of this frame
 * @dy: (out) (optional): motion along y
 * @valid: (out) (optional): whether the sample was measured (a foreground sample with a reliable
 *   match); where not, the vector means nothing
 *
 * gst_loco_flow_meta_get_vector() on data the caller mapped once, for C code reading many
 * samples of a frame. The same checks: nothing is read outside @map.
 *
 * Returns: %TRUE when the sample was read; %FALSE when @index, @col or @row is out of range or
 *   the field does not lie within @map (then the outputs are left as they were)
 */
gboolean
gst_loco_flow_meta_get_vector_mapped (const GstLocoFlowMeta *meta, const GstMapInfo *map,
    guint index, guint col, guint row, gfloat *dx, gfloat *dy, gboolean *valid)
{
  const GstLocoFlowField *field;
  gsize i;
  gfloat v[2];

  g_return_val_if_fail (meta != NULL && map != NULL, FALSE);
  if (index >= meta->n_fields)
    return FALSE;
  field = &meta->fields[index];
  if (col >= field->cols || row >= field->rows || !loco_flow_field_fits (field, map->size))
    return FALSE;
  i = (gsize)row * field->cols + col;
  /* memcpy: the offsets need not keep the floats aligned. */
  memcpy (v, map->data + field->vectors_offset + i * 2 * sizeof (gfloat), sizeof (v));
  if (dx)
    *dx = v[0] * meta->vector_scale_x;
  if (dy)
    *dy = v[1] * meta->vector_scale_y;
  if (valid)
    *valid = map->data[field->valid_offset + i] != 0;
  return TRUE;
}

/**
 * gst_loco_flow_meta_get_vector:
 * @meta: a flow meta
 * @index: which field, 0 to @n_fields - 1 (a track's: the one whose @tracking_id it is)
 * @col: sample column, 0 to the field's @cols - 1
 * @row: sample row, 0 to the field's @rows - 1
 * @dx: (out) (optional): motion along x from the previous frame to this one, pixels of this frame
 * @dy: (out) (optional): motion along y
 * @valid: (out) (optional): whether the sample was measured (a foreground sample with a reliable
 *   match); where not, the vector means nothing
 *
 * The flow at sample (@col, @row) of a field: the sample sits at (@x + @col·@step_x,
 * @y + @row·@step_y) and moved by (@dx, @dy), in pixels of the frame the meta is on (the meta's
 * vector scale applied). The indices are checked against the field and the field against the
 * size of the meta's @data, so a malformed meta reads as missing samples, never outside the
 * data. Maps @data for each call: C code reading whole fields maps it once and calls
 * gst_loco_flow_meta_get_vector_mapped().
 *
 * Returns: %TRUE when the sample was read; %FALSE when @index, @col or @row is out of range, the
 *   field does not lie within the data or the data cannot be mapped (then the outputs are left
 *   as they were)
 */
gboolean
gst_loco_flow_meta_get_vector (const GstLocoFlowMeta *meta, guint index, guint col, guint row,
    gfloat *dx, gfloat *dy, gboolean *valid)
{
  GstMapInfo map;
  gboolean read;

  g_return_val_if_fail (meta != NULL, FALSE);
  if (index >= meta->n_fields || !meta->data || !gst_buffer_map (meta->data, &map, GST_MAP_READ))
    return FALSE;
  read = gst_loco_flow_meta_get_vector_mapped (meta, &map, index, col, row, dx, dy, valid);
  gst_buffer_unmap (meta->data, &map);
  return read;
}
