// SPDX-License-Identifier: LGPL-2.1-or-later
/* gst-locomotion: draws tracked people, their gait state and decoded pose on the video
 * Copyright (C) 2026 gst-locomotion developers
 *
 * This library is free software; you can redistribute it and/or modify it under the terms of the
 * GNU Library General Public License as published by the Free Software Foundation; either
 * version 2 of the License, or (at your option) any later version.
 */

/**
 * SECTION:element-skeletonoverlay
 * @title: skeletonoverlay
 *
 * Draws what the locomotion elements found on the frames themselves, as in the paper's Fig. 4:
 * per track its box and id, a label with the mode, phase and confidence ("3 walk W9 0.87"), and
 * the full-body skeleton of the decoded 3D pose projected into the frame, each track in its own
 * stable colour. Optional: the measured flow as arrows, the foreground mask as a tint, a
 * scrolling state timeline per track (Fig. 3), the skeletons alone on a dark background
 * (Fig. 5, third row), and an inset showing the recovered 3D poses on the ground plane from the
 * side or from above (Fig. 5(b)).
 *
 * Draws in place on I420, YV12, NV12, GRAY8 and packed RGB frames (no conversion or copy of the
 * frame). Reads the #GstLocoTrackMeta of `humantrack` and the #GstLocoStateMeta of
 * `locomotiondecode` (and, when asked, the #GstLocoFlowMeta of `motionflow` and the
 * #GstLocoMaskMeta of `bgsub`); without them it warns once and passes frames through unchanged.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 filesrc location=/usr/share/doc/opencv-doc/examples/data/vtest.avi ! \
 *     decodebin ! videoconvert ! bgsub ! \
 *     humantrack camera=examples/cameras/pets09-view001.yml framerate=7/1 ! motionflow ! \
 *     locomotiondecode ! skeletonoverlay view=top show-timeline=true ! videoconvert ! \
 *     autovideosink
 * ]| shows each person's skeleton, state and a top view of the scene.
 */

#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstskeletonoverlay.h"
#include "gstlococonvert.h"
#include "gstlocoframe.h"

#include <gst/locomotion/locomotion.h>
#include <locomotion/overlay.hpp>
#include <locomotion/overlay_canvas.hpp>
#include <locomotion/overlay_timeline.hpp>
#include <locomotion/overlay_view.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_skeleton_overlay_debug);
#define GST_CAT_DEFAULT gst_skeleton_overlay_debug

enum {
  PROP_0,
  PROP_SHOW_BOXES,
  PROP_SHOW_LABELS,
  PROP_SHOW_SKELETON,
  PROP_SHOW_FLOW,
  PROP_SHOW_MASK,
  PROP_SHOW_TIMELINE,
  PROP_TIMELINE_FRAMES,
  PROP_MODEL_ONLY,
  PROP_VIEW,
  PROP_LINE_WIDTH,
};

typedef enum {
  GST_SKELETON_OVERLAY_VIEW_NONE,
  GST_SKELETON_OVERLAY_VIEW_SIDE,
  GST_SKELETON_OVERLAY_VIEW_TOP,
} GstSkeletonOverlayView;

#define DEFAULT_PROP_SHOW_BOXES TRUE
#define DEFAULT_PROP_SHOW_LABELS TRUE
#define DEFAULT_PROP_SHOW_SKELETON TRUE
#define DEFAULT_PROP_SHOW_FLOW FALSE
#define DEFAULT_PROP_SHOW_MASK FALSE
#define DEFAULT_PROP_SHOW_TIMELINE FALSE
#define DEFAULT_PROP_TIMELINE_FRAMES 100
#define DEFAULT_PROP_MODEL_ONLY FALSE
#define DEFAULT_PROP_VIEW GST_SKELETON_OVERLAY_VIEW_NONE
#define DEFAULT_PROP_LINE_WIDTH 0

/* What to draw, copied from the properties once per frame. */
struct GstSkeletonOverlaySettings {
  bool show_boxes = DEFAULT_PROP_SHOW_BOXES;
  bool show_labels = DEFAULT_PROP_SHOW_LABELS;
  bool show_skeleton = DEFAULT_PROP_SHOW_SKELETON;
  bool show_flow = DEFAULT_PROP_SHOW_FLOW;
  bool show_mask = DEFAULT_PROP_SHOW_MASK;
  bool show_timeline = DEFAULT_PROP_SHOW_TIMELINE;
  int timeline_frames = DEFAULT_PROP_TIMELINE_FRAMES;
  bool model_only = DEFAULT_PROP_MODEL_ONLY;
  GstSkeletonOverlayView view = DEFAULT_PROP_VIEW;
  int line_width = DEFAULT_PROP_LINE_WIDTH;
};

struct GstSkeletonOverlayPrivate {
  /* Properties (under the object lock). */
  GstSkeletonOverlaySettings settings;

  /* Streaming state; the vectors and scratch keep their storage so that a warm stream draws
   * without allocating. */
  locomotion::StateTimeline timeline{ DEFAULT_PROP_TIMELINE_FRAMES };
  std::vector<locomotion::OverlayPerson> people;
  std::vector<int> ids, states;
  std::string label;
  locomotion::TintScratch tint;
  /* A flow field's samples as read through the meta's accessor, for drawing. */
  std::vector<cv::Point2f> flow_vectors;
  std::vector<std::uint8_t> flow_valid;
  bool warned_no_metas = false;
  bool warned_no_states = false;
};

struct _GstSkeletonOverlay {
  GstVideoFilter parent;
  GstSkeletonOverlayPrivate *priv;
};

#define gst_skeleton_overlay_parent_class parent_class
G_DEFINE_TYPE (GstSkeletonOverlay, gst_skeleton_overlay, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE (
    skeletonoverlay, "skeletonoverlay", GST_RANK_NONE, GST_TYPE_SKELETON_OVERLAY);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK,
    GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (LOCO_VIDEO_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE (
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (LOCO_VIDEO_FORMATS)));

/* Dark background of model-only drawing, and the tint of foreground pixels. */
static const locomotion::Rgb model_background = { 24, 26, 32 };
static const locomotion::Rgb mask_tint = { 40, 220, 255 };

GType
gst_skeleton_overlay_view_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    { GST_SKELETON_OVERLAY_VIEW_NONE, "No novel-viewpoint inset", "none" },
    { GST_SKELETON_OVERLAY_VIEW_SIDE,
        "Inset of the 3D poses seen from the side (world X to the right, up is up)", "side" },
    { GST_SKELETON_OVERLAY_VIEW_TOP,
        "Inset of the 3D poses seen from above (world X to the right, Y up)", "top" },
    { 0, NULL, NULL },
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstSkeletonOverlayView", values));
  return type;
}

static void gst_skeleton_overlay_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec);
static void gst_skeleton_overlay_get_property (
    GObject *object, guint prop_id, GValue *value, GParamSpec *pspec);
static void gst_skeleton_overlay_finalize (GObject *object);
static gboolean gst_skeleton_overlay_stop (GstBaseTransform *trans);
static gboolean gst_skeleton_overlay_sink_event (GstBaseTransform *trans, GstEvent *event);
static gboolean gst_skeleton_overlay_set_info (GstVideoFilter *filter, GstCaps *incaps,
    GstVideoInfo *in_info, GstCaps *outcaps, GstVideoInfo *out_info);
static GstFlowReturn gst_skeleton_overlay_transform_frame_ip (
    GstVideoFilter *filter, GstVideoFrame *frame);

static void
gst_skeleton_overlay_class_init (GstSkeletonOverlayClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags flags =
      (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);

  gobject_class->set_property = gst_skeleton_overlay_set_property;
  gobject_class->get_property = gst_skeleton_overlay_get_property;
  gobject_class->finalize = gst_skeleton_overlay_finalize;

  /**
   * GstSkeletonOverlay:show-boxes:
   *
   * Draws each track's box.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_BOXES,
      g_param_spec_boolean ("show-boxes", "Show boxes",
          "Draw each track's bounding box in the track's colour", DEFAULT_PROP_SHOW_BOXES, flags));
  /**
   * GstSkeletonOverlay:show-labels:
   *
   * Draws each track's label.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_LABELS,
      g_param_spec_boolean ("show-labels", "Show labels",
          "Draw a label per track: id, mode, phase (W1-W16, R1-R16) and confidence, e.g. "
          "\"3 walk W9 0.87\" (only the id without a decoded state)",
          DEFAULT_PROP_SHOW_LABELS, flags));
  /**
   * GstSkeletonOverlay:show-skeleton:
   *
   * Draws the decoded pose.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_SKELETON,
      g_param_spec_boolean ("show-skeleton", "Show skeleton",
          "Draw the full-body skeleton of each track's decoded pose projected into the frame",
          DEFAULT_PROP_SHOW_SKELETON, flags));
  /**
   * GstSkeletonOverlay:show-flow:
   *
   * Draws the measured optical flow.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_FLOW,
      g_param_spec_boolean ("show-flow", "Show flow",
          "Draw the flow of motionflow's meta as arrows (subsampled, four times their length)",
          DEFAULT_PROP_SHOW_FLOW, flags));
  /**
   * GstSkeletonOverlay:show-mask:
   *
   * Tints the foreground.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_MASK,
      g_param_spec_boolean ("show-mask", "Show mask",
          "Tint the foreground pixels of bgsub's mask meta (shadows are left untinted)",
          DEFAULT_PROP_SHOW_MASK, flags));
  /**
   * GstSkeletonOverlay:show-timeline:
   *
   * Draws the state timelines.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_TIMELINE,
      g_param_spec_boolean ("show-timeline", "Show timeline",
          "Draw a scrolling strip per track at the bottom of the frame: its state 0-32 (walk "
          "0-15, run 16-31, stand 32) over the last timeline-frames frames, newest on the right",
          DEFAULT_PROP_SHOW_TIMELINE, flags));
  /**
   * GstSkeletonOverlay:timeline-frames:
   *
   * Length of the state timelines.
   */
  g_object_class_install_property (gobject_class, PROP_TIMELINE_FRAMES,
      g_param_spec_int ("timeline-frames", "Timeline frames",
          "Frames of history shown by the state timelines (changing it clears the history)", 2,
          10000, DEFAULT_PROP_TIMELINE_FRAMES, flags));
  /**
   * GstSkeletonOverlay:model-only:
   *
   * Draws on a plain background instead of the video.
   */
  g_object_class_install_property (gobject_class, PROP_MODEL_ONLY,
      g_param_spec_boolean ("model-only", "Model only",
          "Replace the video with a plain dark background and draw only the overlays on it",
          DEFAULT_PROP_MODEL_ONLY, flags));
  /**
   * GstSkeletonOverlay:view:
   *
   * A novel-viewpoint inset.
   */
  g_object_class_install_property (gobject_class, PROP_VIEW,
      g_param_spec_enum ("view", "View",
          "Inset in the top-right third of the frame drawing the recovered 3D poses on the "
          "ground plane seen from the side or from above, fitted to the people, with a metre "
          "grid",
          GST_TYPE_SKELETON_OVERLAY_VIEW, DEFAULT_PROP_VIEW, flags));
  /**
   * GstSkeletonOverlay:line-width:
   *
   * Stroke width.
   */
  g_object_class_install_property (gobject_class, PROP_LINE_WIDTH,
      g_param_spec_int ("line-width", "Line width",
          "Width of lines in pixels (0 = automatic: one pixel per 270 lines of frame height)", 0,
          64, DEFAULT_PROP_LINE_WIDTH, flags));

  gst_element_class_set_static_metadata (element_class, "Locomotion overlay", "Filter/Effect/Video",
      "Draws each tracked person's box, id, gait mode and phase and decoded skeleton on the "
      "video, with optional flow, mask, state timeline and a side or top view",
      "gst-locomotion developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->stop = GST_DEBUG_FUNCPTR (gst_skeleton_overlay_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_skeleton_overlay_sink_event);
  trans_class->passthrough_on_same_caps = FALSE;
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_skeleton_overlay_set_info);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_skeleton_overlay_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_SKELETON_OVERLAY_VIEW, (GstPluginAPIFlags)0);
  GST_DEBUG_CATEGORY_INIT (
      gst_skeleton_overlay_debug, "skeletonoverlay", 0, "Locomotion overlay drawing");
}

static void
gst_skeleton_overlay_init (GstSkeletonOverlay *self)
{
  self->priv = new GstSkeletonOverlayPrivate ();
  /* As videoconvert does: a frame already late for the sink is not drawn (#GstBaseTransform:qos,
   * on by default). */
  gst_base_transform_set_qos_enabled (GST_BASE_TRANSFORM (self), TRUE);
}

static void
gst_skeleton_overlay_finalize (GObject *object)
{
  GstSkeletonOverlay *self = GST_SKELETON_OVERLAY (object);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_skeleton_overlay_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec)
{
  GstSkeletonOverlay *self = GST_SKELETON_OVERLAY (object);
  GstSkeletonOverlaySettings &s = self->priv->settings;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_SHOW_BOXES:
      s.show_boxes = g_value_get_boolean (value);
      break;
    case PROP_SHOW_LABELS:
      s.show_labels = g_value_get_boolean (value);
      break;
    case PROP_SHOW_SKELETON:
      s.show_skeleton = g_value_get_boolean (value);
      break;
    case PROP_SHOW_FLOW:
      s.show_flow = g_value_get_boolean (value);
      break;
    case PROP_SHOW_MASK:
      s.show_mask = g_value_get_boolean (value);
      break;
    case PROP_SHOW_TIMELINE:
      s.show_timeline = g_value_get_boolean (value);
      break;
    case PROP_TIMELINE_FRAMES:
      s.timeline_frames = g_value_get_int (value);
      break;
    case PROP_MODEL_ONLY:
      s.model_only = g_value_get_boolean (value);
      break;
    case PROP_VIEW:
      s.view = (GstSkeletonOverlayView)g_value_get_enum (value);
      break;
    case PROP_LINE_WIDTH:
      s.line_width = g_value_get_int (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_skeleton_overlay_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstSkeletonOverlay *self = GST_SKELETON_OVERLAY (object);
  const GstSkeletonOverlaySettings &s = self->priv->settings;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_SHOW_BOXES:
      g_value_set_boolean (value, s.show_boxes);
      break;
    case PROP_SHOW_LABELS:
      g_value_set_boolean (value, s.show_labels);
      break;
    case PROP_SHOW_SKELETON:
      g_value_set_boolean (value, s.show_skeleton);
      break;
    case PROP_SHOW_FLOW:
      g_value_set_boolean (value, s.show_flow);
      break;
    case PROP_SHOW_MASK:
      g_value_set_boolean (value, s.show_mask);
      break;
    case PROP_SHOW_TIMELINE:
      g_value_set_boolean (value, s.show_timeline);
      break;
    case PROP_TIMELINE_FRAMES:
      g_value_set_int (value, s.timeline_frames);
      break;
    case PROP_MODEL_ONLY:
      g_value_set_boolean (value, s.model_only);
      break;
    case PROP_VIEW:
      g_value_set_enum (value, s.view);
      break;
    case PROP_LINE_WIDTH:
      g_value_set_int (value, s.line_width);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static gboolean
gst_skeleton_overlay_stop (GstBaseTransform *trans)
{
  GstSkeletonOverlayPrivate *p = GST_SKELETON_OVERLAY (trans)->priv;
  p->timeline.clear ();
  p->warned_no_metas = p->warned_no_states = false;
  return TRUE;
}

static gboolean
gst_skeleton_overlay_sink_event (GstBaseTransform *trans, GstEvent *event)
{
  /* After a flushing seek the history is of another part of the stream. */
  if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP)
    GST_SKELETON_OVERLAY (trans)->priv->timeline.clear ();
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

static gboolean
gst_skeleton_overlay_set_info (GstVideoFilter *filter, GstCaps *incaps, GstVideoInfo *in_info,
    GstCaps *outcaps, GstVideoInfo *out_info)
{
  (void)incaps;
  (void)outcaps;
  (void)in_info;
  (void)out_info;
  GST_SKELETON_OVERLAY (filter)->priv->timeline.clear ();
  return TRUE;
}

/* A canvas over the mapped frame's own planes, in the frame's colour encoding. */
static locomotion::Canvas
gst_skeleton_overlay_canvas (GstVideoFrame *frame)
{
  const GstVideoFormat fmt = GST_VIDEO_FRAME_FORMAT (frame);
  const GstVideoFormatInfo *finfo = frame->info.finfo;
  locomotion::YuvEncoding encoding;
  gdouble kr, kb;
  if (gst_video_color_matrix_get_Kr_Kb (frame->info.colorimetry.matrix, &kr, &kb)) {
    encoding.kr = kr;
    encoding.kb = kb;
  }
  encoding.full_range = frame->info.colorimetry.range == GST_VIDEO_COLOR_RANGE_0_255;
  switch (fmt) {
    case GST_VIDEO_FORMAT_BGR:
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA:
      return locomotion::Canvas::bgr (loco_frame_plane (frame, 0));
    case GST_VIDEO_FORMAT_RGB:
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA:
      return locomotion::Canvas::rgb (loco_frame_plane (frame, 0));
    case GST_VIDEO_FORMAT_GRAY8:
      return locomotion::Canvas::gray (loco_frame_plane (frame, 0));
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_YV12:
      /* YV12 is I420 with U and V swapped: ask the format which plane holds each. */
      return locomotion::Canvas::yuv420_planar (loco_frame_plane (frame, 0),
          loco_frame_plane (frame, GST_VIDEO_FORMAT_INFO_PLANE (finfo, 1)),
          loco_frame_plane (frame, GST_VIDEO_FORMAT_INFO_PLANE (finfo, 2)), encoding);
    case GST_VIDEO_FORMAT_NV12:
      return locomotion::Canvas::yuv420_semi_planar (
          loco_frame_plane (frame, 0), loco_frame_plane (frame, 1), encoding);
    default:
      throw std::invalid_argument (std::string ("skeletonoverlay cannot draw on ") +
                                   gst_video_format_to_string (fmt) +
                                   " frames: put videoconvert before it");
  }
}

/* The people of this frame: every track the tracker saw in it (with its state when decoded), then
 * states of tracks that the track meta does not list. A lost track's box is only the tracker's
 * prediction, often on empty ground: it is not drawn. */
static void
gst_skeleton_overlay_collect (
    GstSkeletonOverlayPrivate *p, const GstLocoTrackMeta *tracks, const GstLocoStateMeta *states)
{
  p->people.clear ();
  if (tracks) {
    for (guint i = 0; i < tracks->n_tracks; i++) {
      const GstLocoTrack &t = tracks->tracks[i];
      if (t.status == GST_LOCO_TRACK_LOST)
        continue;
      locomotion::OverlayPerson op;
      op.id = (int)t.tracking_id;
      op.has_box = true;
      op.box = cv::Rect2f (t.x, t.y, t.w, t.h);
      const GstLocoState *s = states ? gst_loco_state_meta_find (states, t.tracking_id) : NULL;
      if (s)
        loco_state_to_overlay (*s, op);
      p->people.push_back (op);
    }
  }
  if (states) {
    for (guint i = 0; i < states->n_states; i++) {
      const GstLocoState &s = states->states[i];
      if (tracks && gst_loco_track_meta_find (tracks, s.tracking_id))
        continue;
      locomotion::OverlayPerson op;
      op.id = (int)s.tracking_id;
      loco_state_to_overlay (s, op);
      p->people.push_back (op);
    }
  }
  p->ids.clear ();
  p->states.clear ();
  for (const auto &op : p->people) {
    p->ids.push_back (op.id);
    p->states.push_back (op.has_state ? op.state : -1);
  }
}

static void
gst_skeleton_overlay_draw_mask (
    GstSkeletonOverlay *self, locomotion::Canvas &canvas, const GstLocoMaskMeta *meta)
{
  GstMapInfo map;
  if (!meta->mask || !gst_buffer_map (meta->mask, &map, GST_MAP_READ)) {
    GST_WARNING_OBJECT (self, "cannot map the foreground mask: not tinted");
    return;
  }
  if (meta->mask_width == 0 || meta->mask_height == 0 || meta->mask_stride < meta->mask_width ||
      map.size < (gsize)meta->mask_stride * (meta->mask_height - 1) + meta->mask_width) {
    gst_buffer_unmap (meta->mask, &map);
    throw std::runtime_error ("the GstLocoMaskMeta says " + std::to_string (meta->mask_width) +
                              "x" + std::to_string (meta->mask_height) + " with stride " +
                              std::to_string (meta->mask_stride) + " but its buffer holds " +
                              std::to_string (map.size) +
                              " bytes (fix the element that "
                              "attached it)");
  }
  try {
    const cv::Mat mask (
        (int)meta->mask_height, (int)meta->mask_width, CV_8UC1, map.data, meta->mask_stride);
    canvas.tint (mask, 200, mask_tint, 0.45, self->priv->tint);
  } catch (...) {
    gst_buffer_unmap (meta->mask, &map);
    throw;
  }
  gst_buffer_unmap (meta->mask, &map);
}

static void
gst_skeleton_overlay_draw_flow (GstSkeletonOverlay *self, locomotion::Canvas &canvas,
    const GstLocoFlowMeta *meta, const locomotion::OverlayStyle &style)
{
  GstMapInfo map;
  if (!meta->data || !gst_buffer_map (meta->data, &map, GST_MAP_READ))
    return; /* a meta with no fields (the first frame) has no data */
  GstSkeletonOverlayPrivate *p = self->priv;
  for (guint i = 0; i < meta->n_fields; i++) {
    locomotion::FlowGridView view;
    if (!loco_flow_view_from_meta (meta, map, i, p->flow_vectors, p->flow_valid, view)) {
      GST_WARNING_OBJECT (self, "flow field of track %u lies outside its data: not drawn",
          meta->fields[i].tracking_id);
      continue;
    }
    try {
      locomotion::draw_flow (canvas, view, style);
    } catch (...) {
      gst_buffer_unmap (meta->data, &map);
      throw;
    }
  }
  gst_buffer_unmap (meta->data, &map);
}

static GstFlowReturn
gst_skeleton_overlay_transform_frame_ip (GstVideoFilter *filter, GstVideoFrame *frame)
{
  GstSkeletonOverlay *self = GST_SKELETON_OVERLAY (filter);
  GstSkeletonOverlayPrivate *p = self->priv;
  GstBuffer *buffer = frame->buffer;

  const GstLocoTrackMeta *tracks = gst_buffer_get_loco_track_meta (buffer);
  const GstLocoStateMeta *states = gst_buffer_get_loco_state_meta (buffer);
  if (!tracks && !states) {
    if (!p->warned_no_metas) {
      GST_ELEMENT_WARNING (self, STREAM, FAILED,
          ("skeletonoverlay got frames without tracks or decoded states."),
          ("No GstLocoTrackMeta or GstLocoStateMeta on the buffer: put humantrack (after bgsub) "
           "and locomotiondecode (after motionflow) before skeletonoverlay. Frames pass through "
           "unchanged."));
      p->warned_no_metas = true;
    }
    return GST_FLOW_OK;
  }

  GST_OBJECT_LOCK (self);
  const GstSkeletonOverlaySettings s = p->settings;
  GST_OBJECT_UNLOCK (self);

  if (!states && !p->warned_no_states && (s.show_skeleton || s.show_labels)) {
    GST_ELEMENT_WARNING (self, STREAM, FAILED,
        ("skeletonoverlay got tracks without decoded states."),
        ("No GstLocoStateMeta on the buffer: put locomotiondecode before skeletonoverlay to draw "
         "poses and gait labels. Only boxes and ids are drawn."));
    p->warned_no_states = true;
  }

  try {
    gst_skeleton_overlay_collect (p, tracks, states);
    if (p->timeline.length () != s.timeline_frames)
      p->timeline.set_length (s.timeline_frames);
    p->timeline.push_frame (p->ids, p->states);

    locomotion::Canvas canvas = gst_skeleton_overlay_canvas (frame);
    const locomotion::OverlayStyle style =
        locomotion::overlay_style (GST_VIDEO_FRAME_HEIGHT (frame), s.line_width);

    if (s.model_only)
      canvas.fill (model_background);
    if (s.show_mask) {
      if (const GstLocoMaskMeta *mask = gst_buffer_get_loco_mask_meta (buffer))
        gst_skeleton_overlay_draw_mask (self, canvas, mask);
    }
    if (s.show_flow) {
      if (const GstLocoFlowMeta *flow = gst_buffer_get_loco_flow_meta (buffer))
        gst_skeleton_overlay_draw_flow (self, canvas, flow, style);
    }
    for (const auto &op : p->people) {
      if (s.show_boxes)
        locomotion::draw_box (canvas, op, style);
      if (s.show_skeleton)
        locomotion::draw_skeleton (canvas, op, style);
    }
    /* Labels last so that no skeleton hides them. */
    if (s.show_labels)
      for (const auto &op : p->people)
        locomotion::draw_label (canvas, op, style, p->label);
    if (s.show_timeline)
      locomotion::draw_timeline (canvas, p->timeline, style, p->label);
    if (s.view != GST_SKELETON_OVERLAY_VIEW_NONE) {
      const locomotion::OverlayView view = s.view == GST_SKELETON_OVERLAY_VIEW_SIDE
                                               ? locomotion::OverlayView::Side
                                               : locomotion::OverlayView::Top;
      const cv::Rect inset = locomotion::view_inset_rect (canvas.size ());
      if (inset.width > 0 && inset.height > 0)
        locomotion::draw_view (
            canvas, locomotion::fit_view (view, p->people, inset), p->people, style);
    }
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, STREAM, FAILED,
        ("Drawing the locomotion overlay failed: %s", e.what ()),
        ("%s. Check that locomotiondecode comes before skeletonoverlay and that nothing between "
         "them rewrites the metas; if so, report this with the pipeline and "
         "GST_DEBUG=skeletonoverlay:5.",
            e.what ()));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}
