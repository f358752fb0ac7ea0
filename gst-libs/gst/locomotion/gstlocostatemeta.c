/* gst-locomotion metadata library: decoded locomotion states and poses (locomotiondecode).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocostatemeta.h"
#include "gstlocometa-private.h"

GType
gst_loco_state_meta_api_get_type (void)
{
  static GType type = 0;
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, loco_meta_api_register ("GstLocoStateMetaAPI"));
  return type;
}

static gboolean
loco_state_meta_init (GstMeta *meta, gpointer params, GstBuffer *buffer)
{
  GstLocoStateMeta *m = (GstLocoStateMeta *)meta;
  (void)params;
  (void)buffer;
  m->n_states = 0;
  m->states = NULL;
  return TRUE;
}

static void
loco_state_meta_free (GstMeta *meta, GstBuffer *buffer)
{
  GstLocoStateMeta *m = (GstLocoStateMeta *)meta;
  (void)buffer;
  g_free (m->states);
  m->states = NULL;
}

static gboolean
loco_state_meta_transform (
    GstBuffer *dest, GstMeta *meta, GstBuffer *buffer, GQuark type, gpointer data)
{
  GstLocoStateMeta *src = (GstLocoStateMeta *)meta;
  GstLocoStateMeta *dst;
  gdouble sx = 1.0, sy = 1.0;
  guint i, j;
  (void)buffer;

  if (!GST_META_TRANSFORM_IS_COPY (type) && !loco_meta_scale_factors (type, data, &sx, &sy))
    return FALSE;
  dst = gst_buffer_add_loco_state_meta (dest, src->states, src->n_states);
  if (!dst)
    return FALSE;
  /* 3D joints are in metres and stay; their projections follow the frame. */
  for (i = 0; i < dst->n_states; i++)
    for (j = 0; j < GST_LOCO_N_JOINTS; j++) {
      dst->states[i].joints2d[j][0] *= sx;
      dst->states[i].joints2d[j][1] *= sy;
    }
  return TRUE;
}

const GstMetaInfo *
gst_loco_state_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **)&info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_LOCO_STATE_META_API_TYPE, "GstLocoStateMeta",
        sizeof (GstLocoStateMeta), loco_state_meta_init, loco_state_meta_free,
        loco_state_meta_transform);
    g_once_init_leave ((GstMetaInfo **)&info, (GstMetaInfo *)mi);
  }
  return info;
}

GstLocoStateMeta *
gst_buffer_add_loco_state_meta (GstBuffer *buffer, const GstLocoState *states, guint n_states)
{
  GstLocoStateMeta *m;

  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  g_return_val_if_fail (n_states == 0 || states != NULL, NULL);
  m = (GstLocoStateMeta *)gst_buffer_add_meta (buffer, GST_LOCO_STATE_META_INFO, NULL);
  if (!m)
    return NULL;
  m->states = n_states ? g_memdup2 (states, sizeof (GstLocoState) * n_states) : NULL;
  m->n_states = n_states;
  return m;
}

const GstLocoState *
gst_loco_state_meta_find (const GstLocoStateMeta *meta, guint tracking_id)
{
  guint i;
  g_return_val_if_fail (meta != NULL, NULL);
  for (i = 0; i < meta->n_states; i++)
    if (meta->states[i].tracking_id == tracking_id)
      return &meta->states[i];
  return NULL;
}
