/* gst-locomotion metadata library
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/locomotion/locomotion-prelude.h>

G_BEGIN_DECLS

/**
 * GstLocoJoint:
 *
 * The joints of the canonical skeleton that the decoded poses carry, in this order. The same
 * order is used by the core library's `locomotion::Joint`.
 */
typedef enum {
  GST_LOCO_JOINT_HIPS,
  GST_LOCO_JOINT_SPINE,
  GST_LOCO_JOINT_NECK,
  GST_LOCO_JOINT_HEAD,
  GST_LOCO_JOINT_LEFT_SHOULDER,
  GST_LOCO_JOINT_LEFT_ELBOW,
  GST_LOCO_JOINT_LEFT_WRIST,
  GST_LOCO_JOINT_RIGHT_SHOULDER,
  GST_LOCO_JOINT_RIGHT_ELBOW,
  GST_LOCO_JOINT_RIGHT_WRIST,
  GST_LOCO_JOINT_LEFT_HIP,
  GST_LOCO_JOINT_LEFT_KNEE,
  GST_LOCO_JOINT_LEFT_ANKLE,
  GST_LOCO_JOINT_LEFT_TOE,
  GST_LOCO_JOINT_RIGHT_HIP,
  GST_LOCO_JOINT_RIGHT_KNEE,
  GST_LOCO_JOINT_RIGHT_ANKLE,
  GST_LOCO_JOINT_RIGHT_TOE,
  GST_LOCO_N_JOINTS
} GstLocoJoint;

/**
 * GstLocoMode:
 *
 * Locomotion modes, numbered as the decoder's states: walking phases are states 0-15, running
 * phases 16-31, standing is state 32.
 */
typedef enum {
  GST_LOCO_MODE_WALK = 0,
  GST_LOCO_MODE_RUN = 1,
  GST_LOCO_MODE_STAND = 2,
} GstLocoMode;

/* Lower-case name of a joint ("left-knee"), or NULL when out of range. */
GST_LOCOMOTION_API
const gchar *gst_loco_joint_get_name (GstLocoJoint joint);

/* "walk", "run" or "stand"; NULL when out of range. */
GST_LOCOMOTION_API
const gchar *gst_loco_mode_get_name (GstLocoMode mode);

/**
 * gst_loco_skeleton_get_pairs: (skip)
 * @n_pairs: (out) (optional): receives the number of pairs
 *
 * The bones of the skeleton as (parent, child) joint pairs, like the skeleton pairs of
 * GStreamer's analytics keypoints. From bindings: gst_loco_skeleton_get_pair().
 *
 * Returns: the pairs, static
 */
GST_LOCOMOTION_API
const GstLocoJoint (*gst_loco_skeleton_get_pairs (guint *n_pairs))[2];

GST_LOCOMOTION_API
gboolean gst_loco_skeleton_get_pair (guint index, GstLocoJoint *parent, GstLocoJoint *child);

G_END_DECLS
