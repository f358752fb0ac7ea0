/* gst-locomotion metadata library: decoded locomotion states and poses (locomotiondecode).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/locomotion/locomotion-prelude.h>
#include <gst/locomotion/gstlocoskeleton.h>

G_BEGIN_DECLS

#define GST_LOCO_STATE_META_API_TYPE (gst_loco_state_meta_api_get_type ())
#define GST_LOCO_STATE_META_INFO (gst_loco_state_meta_get_info ())

/**
 * GstLocoState:
 * @tracking_id: the track decoded
 * @mode: walk, run or stand (the classification)
 * @phase: 0-15 within walking or running, 0 when standing
 * @state: 0-15 walking, 16-31 running, 32 standing (the paper's numbering)
 * @phi: continuous phase in [0, 1) of the gait cycle (0 when standing)
 * @confidence: 0..1, the posterior probability of the decided mode (walk, run or stand, whatever
 *   the phase) given the frames the decoder saw
 * @joints3d: world positions of the decoded pose's joints, metres (world frame, Z up), indexed
 *   by #GstLocoJoint
 * @joints2d: the same joints projected into the frame, pixels of the frame the meta is on
 * @cadence: steps per minute, from how fast the decided phase turned over the last two seconds;
 *   0 when standing and in the first half second of a walk or run
 *
 * The decision of the decoder for one track in one frame: the mode (a classification) and the
 * pose as keypoints with skeleton pairs (gst_loco_skeleton_get_pairs()).
 */
typedef struct {
  guint tracking_id;
  GstLocoMode mode;
  guint phase;
  guint state;
  gfloat phi;
  gfloat confidence;
  gfloat joints3d[GST_LOCO_N_JOINTS][3];
  gfloat joints2d[GST_LOCO_N_JOINTS][2];
  gfloat cadence;
} GstLocoState;

#define GST_TYPE_LOCO_STATE (gst_loco_state_get_type ())

GST_LOCOMOTION_API
GType gst_loco_state_get_type (void);

GST_LOCOMOTION_API
GstLocoState *gst_loco_state_copy (const GstLocoState *state);

GST_LOCOMOTION_API
void gst_loco_state_free (GstLocoState *state);

GST_LOCOMOTION_API
gboolean gst_loco_state_get_joint_3d (
    const GstLocoState *state, GstLocoJoint joint, gfloat *x, gfloat *y, gfloat *z);

GST_LOCOMOTION_API
gboolean gst_loco_state_get_joint_2d (
    const GstLocoState *state, GstLocoJoint joint, gfloat *x, gfloat *y);

/**
 * GstLocoStateMeta:
 * @meta: parent
 * @n_states: number of @states
 * @states: (array length=n_states): one per decoded track
 */
typedef struct {
  GstMeta meta;
  guint n_states;
  GstLocoState *states;
} GstLocoStateMeta;

GST_LOCOMOTION_API
GType gst_loco_state_meta_api_get_type (void);

GST_LOCOMOTION_API
const GstMetaInfo *gst_loco_state_meta_get_info (void);

/* Attaches a copy of states[0..n_states). */
GST_LOCOMOTION_API
GstLocoStateMeta *gst_buffer_add_loco_state_meta (
    GstBuffer *buffer, const GstLocoState *states, guint n_states);

GST_LOCOMOTION_API
GstLocoStateMeta *gst_buffer_get_loco_state_meta (GstBuffer *buffer);
/* In C, the same without a call. */
#define gst_buffer_get_loco_state_meta(b)                                                          \
  ((GstLocoStateMeta *)gst_buffer_get_meta ((b), GST_LOCO_STATE_META_API_TYPE))

/* The decoded state of this track, or NULL. */
GST_LOCOMOTION_API
const GstLocoState *gst_loco_state_meta_find (const GstLocoStateMeta *meta, guint tracking_id);

GST_LOCOMOTION_API
GstLocoState *gst_loco_state_meta_get_state (const GstLocoStateMeta *meta, guint index);

G_END_DECLS
