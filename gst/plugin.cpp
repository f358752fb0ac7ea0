/* gst-locomotion: tracking human locomotion as recognition (Zhao & Nevatia 2002)
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstbgsub.h"
#include "gsthumantrack.h"
#include "gstlocomotiondecode.h"
#include "gstmotionflow.h"
#include "gstskeletonoverlay.h"

#include <gst/locomotion/locomotion.h>

static gboolean
plugin_init (GstPlugin *plugin)
{
  gboolean ret = FALSE;

  gst_loco_metas_init ();
  ret |= GST_ELEMENT_REGISTER (bgsub, plugin);
  ret |= GST_ELEMENT_REGISTER (humantrack, plugin);
  ret |= GST_ELEMENT_REGISTER (locomotiondecode, plugin);
  ret |= GST_ELEMENT_REGISTER (motionflow, plugin);
  ret |= GST_ELEMENT_REGISTER (skeletonoverlay, plugin);
  return ret;
}

GST_PLUGIN_DEFINE (GST_VERSION_MAJOR, GST_VERSION_MINOR, locomotion,
    "Human locomotion: background subtraction, tracking, optical flow, gait decoding", plugin_init,
    VERSION, GST_LICENSE, GST_PACKAGE_NAME, GST_PACKAGE_ORIGIN)
