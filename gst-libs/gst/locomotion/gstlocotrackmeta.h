/* gst-locomotion metadata library: the people that humantrack follows.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/locomotion/locomotion-prelude.h>

G_BEGIN_DECLS

#define GST_LOCO_TRACK_META_API_TYPE (gst_loco_track_meta_api_get_type ())
#define GST_LOCO_TRACK_META_INFO (gst_loco_track_meta_get_info ())

/**
 * GstLocoTrackStatus:
 * @GST_LOCO_TRACK_TENTATIVE: seen for fewer frames than needed to confirm it
 * @GST_LOCO_TRACK_CONFIRMED: a person, measured in this frame
 * @GST_LOCO_TRACK_LOST: a confirmed person not measured in this frame (position predicted)
 */
typedef enum {
  GST_LOCO_TRACK_TENTATIVE,
  GST_LOCO_TRACK_CONFIRMED,
  GST_LOCO_TRACK_LOST,
} GstLocoTrackStatus;

/**
 * GstLocoTrack:
 * @tracking_id: stable identity of the person
 * @status: see #GstLocoTrackStatus
 * @first_seen: running time of the first frame of the track, or GST_CLOCK_TIME_NONE
 * @last_seen: running time of the last frame in which the person was measured
 * @x: image bounding box, left (pixels of the frame the meta is on)
 * @y: box top
 * @w: box width
 * @h: box height
 * @foot_x: image point of the feet (the ground contact), x
 * @foot_y: foot point, y
 * @head_x: image point of the top of the head, x
 * @head_y: head point, y
 * @ground_x: position of the feet on the ground plane, metres (world frame, Z up)
 * @ground_y: ground position, y
 * @height: body height, metres
 * @vx: ground velocity, m/s
 * @vy: ground velocity, m/s
 * @speed: |velocity|, m/s
 * @heading: direction of motion, radians from +X towards +Y (kept while standing)
 * @confidence: 0..1, how sure the tracker is that this is one person
 *
 * One tracked person. Field names follow GStreamer's analytics object-detection and tracking
 * metadata (box + tracking id + first/last seen + lost).
 */
typedef struct {
  guint tracking_id;
  GstLocoTrackStatus status;
  GstClockTime first_seen, last_seen;
  gfloat x, y, w, h;
  gfloat foot_x, foot_y, head_x, head_y;
  gfloat ground_x, ground_y;
  gfloat height;
  gfloat vx, vy, speed, heading;
  gfloat confidence;
} GstLocoTrack;

#define GST_TYPE_LOCO_TRACK (gst_loco_track_get_type ())

GST_LOCOMOTION_API
GType gst_loco_track_get_type (void);

GST_LOCOMOTION_API
GstLocoTrack *gst_loco_track_copy (const GstLocoTrack *track);

GST_LOCOMOTION_API
void gst_loco_track_free (GstLocoTrack *track);

/**
 * GstLocoTrackMeta:
 * @meta: parent
 * @n_tracks: number of @tracks
 * @tracks: (array length=n_tracks): the people in this frame
 *
 * Every track of a frame (also an empty list: "nobody here").
 */
typedef struct {
  GstMeta meta;
  guint n_tracks;
  GstLocoTrack *tracks;
} GstLocoTrackMeta;

GST_LOCOMOTION_API
GType gst_loco_track_meta_api_get_type (void);

GST_LOCOMOTION_API
const GstMetaInfo *gst_loco_track_meta_get_info (void);

/* Attaches a copy of tracks[0..n_tracks). */
GST_LOCOMOTION_API
GstLocoTrackMeta *gst_buffer_add_loco_track_meta (
    GstBuffer *buffer, const GstLocoTrack *tracks, guint n_tracks);

GST_LOCOMOTION_API
GstLocoTrackMeta *gst_buffer_get_loco_track_meta (GstBuffer *buffer);
/* In C, the same without a call. */
#define gst_buffer_get_loco_track_meta(b)                                                          \
  ((GstLocoTrackMeta *)gst_buffer_get_meta ((b), GST_LOCO_TRACK_META_API_TYPE))

/* The track with this id, or NULL. */
GST_LOCOMOTION_API
const GstLocoTrack *gst_loco_track_meta_find (const GstLocoTrackMeta *meta, guint tracking_id);

GST_LOCOMOTION_API
GstLocoTrack *gst_loco_track_meta_get_track (const GstLocoTrackMeta *meta, guint index);

G_END_DECLS
