/* gst-locomotion metadata library: the people that humantrack follows.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocotrackmeta.h"
#include "gstlocometa-private.h"

GType
gst_loco_track_meta_api_get_type (void)
{
  static GType type = 0;
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, loco_meta_api_register ("GstLocoTrackMetaAPI"));
  return type;
}

static gboolean
loco_track_meta_init (GstMeta *meta, gpointer params, GstBuffer *buffer)
{
  GstLocoTrackMeta *m = (GstLocoTrackMeta *)meta;
  (void)params;
  (void)buffer;
  m->n_tracks = 0;
  m->tracks = NULL;
  return TRUE;
}

static void
loco_track_meta_free (GstMeta *meta, GstBuffer *buffer)
{
  GstLocoTrackMeta *m = (GstLocoTrackMeta *)meta;
  (void)buffer;
  g_free (m->tracks);
  m->tracks = NULL;
}

static gboolean
loco_track_meta_transform (
    GstBuffer *dest, GstMeta *meta, GstBuffer *buffer, GQuark type, gpointer data)
{
  GstLocoTrackMeta *src = (GstLocoTrackMeta *)meta;
  GstLocoTrackMeta *dst;
  gdouble sx = 1.0, sy = 1.0;
  guint i;
  (void)buffer;

  if (!GST_META_TRANSFORM_IS_COPY (type) && !loco_meta_scale_factors (type, data, &sx, &sy))
    return FALSE;
  dst = gst_buffer_add_loco_track_meta (dest, src->tracks, src->n_tracks);
  if (!dst)
    return FALSE;
  /* Only image coordinates change with scale; ground-plane values are in metres. */
  for (i = 0; i < dst->n_tracks; i++) {
    GstLocoTrack *t = &dst->tracks[i];
    t->x *= sx;
    t->w *= sx;
    t->foot_x *= sx;
    t->head_x *= sx;
    t->y *= sy;
    t->h *= sy;
    t->foot_y *= sy;
    t->head_y *= sy;
  }
  return TRUE;
}

const GstMetaInfo *
gst_loco_track_meta_get_info (void)
{
  static const GstMetaInfo *info = NULL;
  if (g_once_init_enter ((GstMetaInfo **)&info)) {
    const GstMetaInfo *mi = gst_meta_register (GST_LOCO_TRACK_META_API_TYPE, "GstLocoTrackMeta",
        sizeof (GstLocoTrackMeta), loco_track_meta_init, loco_track_meta_free,
        loco_track_meta_transform);
    g_once_init_leave ((GstMetaInfo **)&info, (GstMetaInfo *)mi);
  }
  return info;
}

/**
 * gst_buffer_add_loco_track_meta: (skip)
 *
 * Attaches the meta (from C: bindings read the metas, the elements add them).
 *
 * Returns: (transfer none): the meta added to the buffer
 */
GstLocoTrackMeta *
gst_buffer_add_loco_track_meta (GstBuffer *buffer, const GstLocoTrack *tracks, guint n_tracks)
{
  GstLocoTrackMeta *m;

  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  g_return_val_if_fail (n_tracks == 0 || tracks != NULL, NULL);
  m = (GstLocoTrackMeta *)gst_buffer_add_meta (buffer, GST_LOCO_TRACK_META_INFO, NULL);
  if (!m)
    return NULL;
  m->tracks = n_tracks ? g_memdup2 (tracks, sizeof (GstLocoTrack) * n_tracks) : NULL;
  m->n_tracks = n_tracks;
  return m;
}

const GstLocoTrack *
gst_loco_track_meta_find (const GstLocoTrackMeta *meta, guint tracking_id)
{
  guint i;
  g_return_val_if_fail (meta != NULL, NULL);
  for (i = 0; i < meta->n_tracks; i++)
    if (meta->tracks[i].tracking_id == tracking_id)
      return &meta->tracks[i];
  return NULL;
}

G_DEFINE_BOXED_TYPE (GstLocoTrack, gst_loco_track, gst_loco_track_copy, gst_loco_track_free)

/**
 * gst_loco_track_copy:
 * @track: a track
 *
 * Returns: (transfer full): a copy of @track, to free with gst_loco_track_free()
 */
GstLocoTrack *
gst_loco_track_copy (const GstLocoTrack *track)
{
  g_return_val_if_fail (track != NULL, NULL);
  return g_memdup2 (track, sizeof (GstLocoTrack));
}

/**
 * gst_loco_track_free:
 * @track: (transfer full): a track from gst_loco_track_copy()
 */
void
gst_loco_track_free (GstLocoTrack *track)
{
  g_free (track);
}

/**
 * gst_loco_track_meta_get_track:
 * @meta: a track meta
 * @index: 0 to @n_tracks - 1
 *
 * The array @tracks for bindings, one element at a time.
 *
 * Returns: (transfer full) (nullable): a copy of the @index-th track, or %NULL past the end
 */
GstLocoTrack *
gst_loco_track_meta_get_track (const GstLocoTrackMeta *meta, guint index)
{
  g_return_val_if_fail (meta != NULL, NULL);
  if (index >= meta->n_tracks)
    return NULL;
  return gst_loco_track_copy (&meta->tracks[index]);
}

/**
 * gst_buffer_get_loco_track_meta:
 * @buffer: a buffer
 *
 * The tracks humantrack attached to @buffer (a macro in C, a function for bindings).
 *
 * Returns: (transfer none) (nullable): the meta, or %NULL
 */
GstLocoTrackMeta *(gst_buffer_get_loco_track_meta)(GstBuffer *buffer)
{
  g_return_val_if_fail (GST_IS_BUFFER (buffer), NULL);
  return (GstLocoTrackMeta *)gst_buffer_get_meta (buffer, GST_LOCO_TRACK_META_API_TYPE);
}
