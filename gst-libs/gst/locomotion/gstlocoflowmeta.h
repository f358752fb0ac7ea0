/* gst-locomotion metadata library: optical flow of each tracked person (motionflow).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/locomotion/locomotion-prelude.h>

G_BEGIN_DECLS

#define GST_LOCO_FLOW_META_API_TYPE (gst_loco_flow_meta_api_get_type ())
#define GST_LOCO_FLOW_META_INFO (gst_loco_flow_meta_get_info ())

/**
 * GstLocoFlowField:
 * @tracking_id: the track whose region this is
 * @x: image position of grid sample (0, 0), pixels of the frame the meta is on
 * @y: grid origin, y
 * @step_x: pixels between neighbouring samples along x
 * @step_y: pixels between neighbouring samples along y
 * @cols: samples per row
 * @rows: rows of samples
 * @vectors_offset: byte offset in the meta's data of cols × rows (dx, dy) float pairs, row-major
 * @valid_offset: byte offset in the meta's data of cols × rows bytes, non-zero where the vector
 *   was measured (a foreground sample with a reliable match)
 *
 * Flow on a regular grid over one track's region: sample (c, r) sits at
 * (x + c·step_x, y + r·step_y) and moved by (dx, dy) from the previous frame to this one.
 */
typedef struct {
  guint tracking_id;
  gfloat x, y, step_x, step_y;
  guint cols, rows;
  gsize vectors_offset, valid_offset;
} GstLocoFlowField;

#define GST_TYPE_LOCO_FLOW_FIELD (gst_loco_flow_field_get_type ())

GST_LOCOMOTION_API
GType gst_loco_flow_field_get_type (void);

GST_LOCOMOTION_API
GstLocoFlowField *gst_loco_flow_field_copy (const GstLocoFlowField *field);

GST_LOCOMOTION_API
void gst_loco_flow_field_free (GstLocoFlowField *field);

/**
 * GstLocoFlowMeta:
 * @meta: parent
 * @n_fields: number of @fields
 * @fields: (array length=n_fields): one field per track
 * @data: the vectors and validity of all fields, shared by reference between copies
 * @vector_scale_x: factor from the stored dx to pixels of this frame (changes with scaling)
 * @vector_scale_y: factor from the stored dy to pixels of this frame
 *
 * Optical flow inside each track's region. Read vectors with gst_loco_flow_meta_get_vector()
 * (it checks every index against the data and applies the scale factors).
 */
typedef struct {
  GstMeta meta;
  guint n_fields;
  GstLocoFlowField *fields;
  GstBuffer *data;
  gfloat vector_scale_x, vector_scale_y;
} GstLocoFlowMeta;

GST_LOCOMOTION_API
GType gst_loco_flow_meta_api_get_type (void);

GST_LOCOMOTION_API
const GstMetaInfo *gst_loco_flow_meta_get_info (void);

/* Attaches fields[0..n_fields) (copied) whose vectors live in data (a ref is taken). */
GST_LOCOMOTION_API
GstLocoFlowMeta *gst_buffer_add_loco_flow_meta (
    GstBuffer *buffer, const GstLocoFlowField *fields, guint n_fields, GstBuffer *data);

GST_LOCOMOTION_API
GstLocoFlowMeta *gst_buffer_get_loco_flow_meta (GstBuffer *buffer);
/* In C, the same without a call. */
#define gst_buffer_get_loco_flow_meta(b)                                                           \
  ((GstLocoFlowMeta *)gst_buffer_get_meta ((b), GST_LOCO_FLOW_META_API_TYPE))

/* The field of this track, or NULL. */
GST_LOCOMOTION_API
const GstLocoFlowField *gst_loco_flow_meta_find (const GstLocoFlowMeta *meta, guint tracking_id);

GST_LOCOMOTION_API
GstLocoFlowField *gst_loco_flow_meta_get_field (const GstLocoFlowMeta *meta, guint index);

GST_LOCOMOTION_API
gboolean gst_loco_flow_meta_get_vector (const GstLocoFlowMeta *meta, guint index, guint col,
    guint row, gfloat *dx, gfloat *dy, gboolean *valid);

GST_LOCOMOTION_API
gboolean gst_loco_flow_meta_get_vector_mapped (const GstLocoFlowMeta *meta, const GstMapInfo *map,
    guint index, guint col, guint row, gfloat *dx, gfloat *dy, gboolean *valid);

/* Bytes that a field of cols × rows samples needs in the data buffer (vectors + validity). */
GST_LOCOMOTION_API
gsize gst_loco_flow_field_data_size (guint cols, guint rows);

G_END_DECLS
