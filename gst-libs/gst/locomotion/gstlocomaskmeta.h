/* gst-locomotion metadata library: the foreground mask of bgsub.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/locomotion/locomotion-prelude.h>

G_BEGIN_DECLS

#define GST_LOCO_MASK_META_API_TYPE (gst_loco_mask_meta_api_get_type ())
#define GST_LOCO_MASK_META_INFO (gst_loco_mask_meta_get_info ())

/* Values of the mask's pixels. */
#define GST_LOCO_MASK_BACKGROUND 0
#define GST_LOCO_MASK_SHADOW 127
#define GST_LOCO_MASK_FOREGROUND 255

/**
 * GstLocoBlob:
 * @x: left of the bounding box, in pixels of the frame the meta is on
 * @y: top of the bounding box
 * @width: width of the box
 * @height: height of the box
 * @area: foreground pixels of the blob, in frame pixels
 * @cx: centroid, x
 * @cy: centroid, y
 *
 * One connected foreground region.
 */
typedef struct {
  gint x, y, width, height;
  guint area;
  gfloat cx, cy;
} GstLocoBlob;

/**
 * GstLocoMaskMeta:
 * @meta: parent
 * @mask: GRAY8 mask, shared by reference between copies: 0 background, 255 foreground, and
 *   127 shadow where the producer was asked to keep shadows
 * @mask_width: columns of @mask
 * @mask_height: rows of @mask
 * @mask_stride: bytes per row of @mask
 * @frame_width: width of the frame the mask covers (the mask may be coarser: its scale is
 *   gst_loco_mask_meta_get_scale())
 * @frame_height: height of the frame the mask covers
 * @n_blobs: number of @blobs
 * @blobs: (array length=n_blobs): foreground regions, in frame pixels
 *
 * The foreground of a frame. Survives copies (queue, tee) and video scaling (the mask is
 * shared, its coordinate space and the blobs follow the new frame size).
 *
 * The mask's scale is always mask pixels per frame pixel, @mask_width / @frame_width across and
 * @mask_height / @frame_height down (bgsub's `scale`: 0.5 for a mask of half the frame's size);
 * read it with gst_loco_mask_meta_get_scale() rather than computing it again.
 */
typedef struct {
  GstMeta meta;
  GstBuffer *mask;
  guint mask_width, mask_height, mask_stride;
  guint frame_width, frame_height;
  guint n_blobs;
  GstLocoBlob *blobs;
} GstLocoMaskMeta;

GST_LOCOMOTION_API
GType gst_loco_mask_meta_api_get_type (void);

GST_LOCOMOTION_API
const GstMetaInfo *gst_loco_mask_meta_get_info (void);

/* Attaches a mask (a ref is taken) covering a frame_width × frame_height frame. */
GST_LOCOMOTION_API
GstLocoMaskMeta *gst_buffer_add_loco_mask_meta (GstBuffer *buffer, GstBuffer *mask,
    guint mask_width, guint mask_height, guint mask_stride, guint frame_width, guint frame_height);

#define gst_buffer_get_loco_mask_meta(b)                                                           \
  ((GstLocoMaskMeta *)gst_buffer_get_meta ((b), GST_LOCO_MASK_META_API_TYPE))

/* Replaces the blobs with a copy of blobs[0..n_blobs). */
GST_LOCOMOTION_API
void gst_loco_mask_meta_set_blobs (GstLocoMaskMeta *meta, const GstLocoBlob *blobs, guint n_blobs);

/* The mask's scale: mask pixels per frame pixel across (*scale_x) and down (*scale_y), e.g. 0.5
 * for a mask of half the frame's size. A frame pixel (x, y) is mask pixel
 * (x * scale_x, y * scale_y); one mask pixel spans 1 / scale frame pixels. FALSE (and 1, 1) for
 * a meta without a frame size. */
GST_LOCOMOTION_API
gboolean gst_loco_mask_meta_get_scale (
    const GstLocoMaskMeta *meta, gdouble *scale_x, gdouble *scale_y);

/* The mask value under frame pixel (x, y), read from mapped mask data; 0 outside the frame. */
GST_LOCOMOTION_API
guint8 gst_loco_mask_meta_value_at (
    const GstLocoMaskMeta *meta, const guint8 *mask_data, gint x, gint y);

G_END_DECLS
