/* gst-locomotion: pools of plain memory buffers for the metas' payloads (masks, flow).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocopool.h"

#include <stdexcept>
#include <string>

GstBufferPool *
loco_buffer_pool_new (gsize size, guint min_buffers, const char *what)
{
  GstBufferPool *pool = gst_buffer_pool_new ();
  GstStructure *config = gst_buffer_pool_get_config (pool);
  gst_buffer_pool_config_set_params (config, NULL, (guint)size, min_buffers, 0);
  if (!gst_buffer_pool_set_config (pool, config) || !gst_buffer_pool_set_active (pool, TRUE)) {
    gst_object_unref (pool);
    throw std::runtime_error (std::string ("could not set up the pool of ") + what + " buffers");
  }
  return pool;
}

void
loco_buffer_pool_clear (GstBufferPool **pool)
{
  if (!*pool)
    return;
  gst_buffer_pool_set_active (*pool, FALSE);
  gst_clear_object (pool);
}

GstBuffer *
loco_buffer_pool_acquire (GstBufferPool *pool, const char *what)
{
  GstBuffer *buf = NULL;
  if (gst_buffer_pool_acquire_buffer (pool, &buf, NULL) != GST_FLOW_OK)
    throw std::runtime_error (std::string ("could not get a ") + what + " buffer");
  return buf;
}
