/* gst-locomotion metadata library: everything an application needs to read the metas.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/locomotion/locomotion-prelude.h>
#include <gst/locomotion/gstlocoskeleton.h>
#include <gst/locomotion/gstlocomaskmeta.h>
#include <gst/locomotion/gstlocotrackmeta.h>
#include <gst/locomotion/gstlocoflowmeta.h>
#include <gst/locomotion/gstlocostatemeta.h>

G_BEGIN_DECLS

/* Registers every meta of the library; call once before use (the plugin does it). */
GST_LOCOMOTION_API
void gst_loco_metas_init (void);

G_END_DECLS
