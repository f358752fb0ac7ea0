/* gst-locomotion metadata library
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "locomotion.h"

void
gst_loco_metas_init (void)
{
  gst_loco_mask_meta_get_info ();
  gst_loco_track_meta_get_info ();
  gst_loco_flow_meta_get_info ();
  gst_loco_state_meta_get_info ();
}
