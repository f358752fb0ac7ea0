/* gst-locomotion: pools of plain memory buffers for the metas' payloads (masks, flow).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>

/* An active pool of buffers of `size` bytes (at least min_buffers kept). A payload goes
 * downstream inside a meta and comes back to the pool when the last meta holding it is freed,
 * so a steady stream allocates nothing. Throws std::runtime_error naming `what` on failure. */
GstBufferPool *loco_buffer_pool_new (gsize size, guint min_buffers, const char *what);

/* Deactivates and releases *pool (nothing when NULL) and sets it to NULL. */
void loco_buffer_pool_clear (GstBufferPool **pool);

/* A buffer from the pool; throws std::runtime_error naming `what` when there is none. */
GstBuffer *loco_buffer_pool_acquire (GstBufferPool *pool, const char *what);
