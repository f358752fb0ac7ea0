/* gst-locomotion metadata library
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocoskeleton.h"

static const gchar *const joint_names[GST_LOCO_N_JOINTS] = {
  "hips",
  "spine",
  "neck",
  "head",
  "left-shoulder",
  "left-elbow",
  "left-wrist",
  "right-shoulder",
  "right-elbow",
  "right-wrist",
  "left-hip",
  "left-knee",
  "left-ankle",
  "left-toe",
  "right-hip",
  "right-knee",
  "right-ankle",
  "right-toe",
};

static const GstLocoJoint skeleton_pairs[][2] = {
  { GST_LOCO_JOINT_HIPS, GST_LOCO_JOINT_SPINE },
  { GST_LOCO_JOINT_SPINE, GST_LOCO_JOINT_NECK },
  { GST_LOCO_JOINT_NECK, GST_LOCO_JOINT_HEAD },
  { GST_LOCO_JOINT_NECK, GST_LOCO_JOINT_LEFT_SHOULDER },
  { GST_LOCO_JOINT_LEFT_SHOULDER, GST_LOCO_JOINT_LEFT_ELBOW },
  { GST_LOCO_JOINT_LEFT_ELBOW, GST_LOCO_JOINT_LEFT_WRIST },
  { GST_LOCO_JOINT_NECK, GST_LOCO_JOINT_RIGHT_SHOULDER },
  { GST_LOCO_JOINT_RIGHT_SHOULDER, GST_LOCO_JOINT_RIGHT_ELBOW },
  { GST_LOCO_JOINT_RIGHT_ELBOW, GST_LOCO_JOINT_RIGHT_WRIST },
  { GST_LOCO_JOINT_HIPS, GST_LOCO_JOINT_LEFT_HIP },
  { GST_LOCO_JOINT_LEFT_HIP, GST_LOCO_JOINT_LEFT_KNEE },
  { GST_LOCO_JOINT_LEFT_KNEE, GST_LOCO_JOINT_LEFT_ANKLE },
  { GST_LOCO_JOINT_LEFT_ANKLE, GST_LOCO_JOINT_LEFT_TOE },
  { GST_LOCO_JOINT_HIPS, GST_LOCO_JOINT_RIGHT_HIP },
  { GST_LOCO_JOINT_RIGHT_HIP, GST_LOCO_JOINT_RIGHT_KNEE },
  { GST_LOCO_JOINT_RIGHT_KNEE, GST_LOCO_JOINT_RIGHT_ANKLE },
  { GST_LOCO_JOINT_RIGHT_ANKLE, GST_LOCO_JOINT_RIGHT_TOE },
};

const gchar *
gst_loco_joint_get_name (GstLocoJoint joint)
{
  if ((guint)joint >= GST_LOCO_N_JOINTS)
    return NULL;
  return joint_names[joint];
}

const gchar *
gst_loco_mode_get_name (GstLocoMode mode)
{
  switch (mode) {
    case GST_LOCO_MODE_WALK:
      return "walk";
    case GST_LOCO_MODE_RUN:
      return "run";
    case GST_LOCO_MODE_STAND:
      return "stand";
  }
  return NULL;
}

const GstLocoJoint (*gst_loco_skeleton_get_pairs (guint *n_pairs))[2]
{
  if (n_pairs)
    *n_pairs = G_N_ELEMENTS (skeleton_pairs);
  return skeleton_pairs;
}

/**
 * gst_loco_skeleton_get_pair:
 * @index: which bone, from 0
 * @parent: (out): the joint nearer the hips
 * @child: (out): the other joint
 *
 * One bone of the skeleton, for bindings (C has gst_loco_skeleton_get_pairs()).
 *
 * Returns: %FALSE past the last bone
 */
gboolean
gst_loco_skeleton_get_pair (guint index, GstLocoJoint *parent, GstLocoJoint *child)
{
  if (index >= G_N_ELEMENTS (skeleton_pairs))
    return FALSE;
  *parent = skeleton_pairs[index][0];
  *child = skeleton_pairs[index][1];
  return TRUE;
}
