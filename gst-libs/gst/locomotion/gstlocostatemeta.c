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

/**
 * gst_buffer_add_loco_state_meta: (skip)
 *
 * Attaches the meta (from C: bindings read the metas, the elements add them).
 *
 * Returns: (transfer none): the meta added to the buffer
 */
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

G_DEFINE_BOXED_TYPE (GstLocoState, gst_loco_state, gst_loco_state_copy, gst_loco_state_free)

/**
 * gst_loco_state_copy:
 * @state: a state
 *
 * Returns: (transfer full): a copy of @state, to free with gst_loco_state_free()
 */
GstLocoState *
gst_loco_state_copy (const GstLocoState *state)
{
  g_return_val_if_fail (state != NULL, NULL);
  return g_memdup2 (state, sizeof (GstLocoState));
}

/**
 * gst_loco_state_free:
 * @state: (transfer full): a state from gst_loco_state_copy()
 */
void
gst_loco_state_free (GstLocoState *state)
{
  g_free (state);
}

/**
 * gst_loco_state_get_joint_3d:
 * @state: a state
 * @joint: which joint
 * @x: (out): world position, metres (Z up)
 * @y: (out): world position, metres
 * @z: (out): height above the ground, metres
 *
 * One joint of the decoded pose in the world, the field @joints3d for bindings.
 *
 * Returns: %FALSE when @joint is out of range
 */
gboolean
gst_loco_state_get_joint_3d (
    const GstLocoState *state, GstLocoJoint joint, gfloat *x, gfloat *y, gfloat *z)
{
  g_return_val_if_fail (state != NULL, FALSE);
  if ((guint)joint >= GST_LOCO_N_JOINTS)
    return FALSE;
  *x = state->joints3d[joint][0];
  *y = state->joints3d[joint][1];
  *z = state->joints3d[joint][2];
  return TRUE;
}

/**
 * gst_loco_state_get_joint_2d:
 * @state: a state
 * @joint: which joint
 * @x: (out): its projection into the frame, pixels
 * @y: (out): its projection, pixels
 *
 * One joint of the decoded pose projected into the frame, the field @joints2d for bindings.
 *
 * Returns: %FALSE when @joint is out of range
 */
gboolean
gst_loco_state_get_joint_2d (const GstLocoState *state, GstLocoJoint joint, gfloat *x, gfloat *y)
{
  g_return_val_if_fail (state != NULL, FALSE);
  if ((guint)joint >= GST_LOCO_N_JOINTS)
    return FALSE;
  *x = state->joints2d[joint][0];
  *y = state->joints2d[joint][1];
  return TRUE;
}

/**
 * gst_loco_state_meta_get_state:
 * @meta: a state meta
 * @index: 0 to @n_states - 1
 *
 * The array @states for bindings, one element at a time.
 *
 * Returns: (transfer full) (nullable): a copy of the @index-th state, or %NULL past the end
 */
GstLocoState *
gst_loco_state_meta_get_state (const GstLocoStateMeta *meta, guint index)
{
  g_return_val_if_fail (meta != NULL, NULL);
  if (index >= meta->n_states)
    return NULL;
  return gst_loco_state_copy (&meta->states[index]);
}

/**
 * gst_buffer_get_loco_state_meta:
 * @buffer: a buffer
 *
 * The states locomotiondecode attached to @buffer (a macro in C, a function for bindings).
 *
 * Returns: (transfer none) (nullable): the meta, or %NULL
 */
GstLocoStateMeta *(gst_buffer_get_loco_state_meta)(GstBuffer *buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (GstLocoStateMeta *)gst_buffer_get_meta (buffer, GST_LOCO_STATE_META_API_TYPE);
}
