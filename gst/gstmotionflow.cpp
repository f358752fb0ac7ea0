// SPDX-License-Identifier: LGPL-2.1-or-later
/* gst-locomotion: optical flow of each tracked person
 * Copyright (C) 2026 gst-locomotion developers
 *
 * This library is free software; you can redistribute it and/or modify it under the terms of the
 * GNU Library General Public License as published by the Free Software Foundation; either
 * version 2 of the License, or (at your option) any later version.
 */

/**
 * SECTION:element-motionflow
 * @title: motionflow
 *
 * Optical flow between the previous and the current frame, only inside each tracked person's
 * box and only on foreground pixels (the paper's "only for the foreground objects"): block
 * matching as in the paper by default, or OpenCV's DIS optical flow. Each frame passes on with a
 * #GstLocoFlowMeta: per track, a grid of flow vectors (pixels per frame, backward differencing:
 * where each sample came from in the previous frame) and which of them were measured.
 *
 * By default (#GstMotionFlow:legs-only) only the lower part of each box is measured, what
 * `locomotiondecode`'s leg templates compare; legs-only=false measures the whole box.
 *
 * Needs the #GstLocoTrackMeta of `humantrack` upstream (and uses the #GstLocoMaskMeta of
 * `bgsub` to keep to the foreground); without tracks it warns once and passes frames on.
 *
 * Flow is measured between consecutive frames only: after a gap in the timestamps (frames a
 * live source or an element upstream answering QoS dropped) or a discontinuity, the frame
 * carries no flow, since motion over two frame periods is not what a template of one shows.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 filesrc location=/usr/share/doc/opencv-doc/examples/data/vtest.avi ! \
 *     decodebin ! videoconvert ! bgsub ! \
 *     humantrack camera=examples/cameras/pets09-view001.yml framerate=7/1 ! \
 *     motionflow show-flow=true ! videoconvert ! autovideosink
 * ]| draws each person's flow as arrows.
 */

#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstmotionflow.h"
#include "gstlococonvert.h"
#include "gstlocoframe.h"
#include "gstlocogap.h"
#include "gstlocopool.h"

#include <gst/locomotion/locomotion.h>
#include <locomotion/flow.hpp>

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_motion_flow_debug);
#define GST_CAT_DEFAULT gst_motion_flow_debug

enum {
  PROP_0,
  PROP_METHOD,
  PROP_BLOCK_SIZE,
  PROP_SEARCH_RANGE,
  PROP_SEARCH,
  PROP_STEP,
  PROP_MIN_CONTRAST,
  PROP_SHOW_FLOW,
  PROP_LEGS_ONLY,
};

typedef enum {
  GST_MOTION_FLOW_METHOD_BLOCK_MATCHING,
  GST_MOTION_FLOW_METHOD_DIS,
} GstMotionFlowMethod;

typedef enum {
  GST_MOTION_FLOW_SEARCH_EXHAUSTIVE,
  GST_MOTION_FLOW_SEARCH_COARSE_TO_FINE,
} GstMotionFlowSearch;

#define DEFAULT_PROP_METHOD GST_MOTION_FLOW_METHOD_BLOCK_MATCHING
#define DEFAULT_PROP_SEARCH GST_MOTION_FLOW_SEARCH_EXHAUSTIVE
#define DEFAULT_PROP_BLOCK_SIZE 7
#define DEFAULT_PROP_SEARCH_RANGE 12
#define DEFAULT_PROP_STEP 2
#define DEFAULT_PROP_MIN_CONTRAST 3.0
#define DEFAULT_PROP_SHOW_FLOW FALSE
#define DEFAULT_PROP_LEGS_ONLY TRUE

struct GstMotionFlowPrivate {
  /* Properties (under the object lock). */
  GstMotionFlowMethod method = DEFAULT_PROP_METHOD;
  int block_size = DEFAULT_PROP_BLOCK_SIZE;
  int search_range = DEFAULT_PROP_SEARCH_RANGE;
  GstMotionFlowSearch search = DEFAULT_PROP_SEARCH;
  int step = DEFAULT_PROP_STEP;
  double min_contrast = DEFAULT_PROP_MIN_CONTRAST;
  bool show_flow = DEFAULT_PROP_SHOW_FLOW;
  bool legs_only = DEFAULT_PROP_LEGS_ONLY;
  bool estimator_dirty = true;

  /* Streaming state. */
  /* One estimator per track slot, so that tracks are measured in parallel (each keeps its own
   * scratch buffers; all have the settings of the first). */
  std::vector<std::unique_ptr<locomotion::FlowEstimator>> estimators;
  std::vector<cv::Rect> boxes;
  std::vector<std::string> errors;
  LocoFrameConverter converter;
  cv::Mat prev;
  bool have_prev = false;
  GstClockTime prev_pts = GST_CLOCK_TIME_NONE;
  bool warned_no_tracks = false;
  bool warned_no_mask = false;
  bool warned_fallback = false;
  std::vector<locomotion::FlowField> fields;
  std::vector<GstLocoFlowField> meta_fields;
  std::vector<guint> ids; /* of the tracks, in the order of fields */
  GstBufferPool *pool = nullptr;
  gsize pool_size = 0;
};

struct _GstMotionFlow {
  GstVideoFilter parent;
  GstMotionFlowPrivate *priv;
};

#define gst_motion_flow_parent_class parent_class
G_DEFINE_TYPE (GstMotionFlow, gst_motion_flow, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE (motionflow, "motionflow", GST_RANK_NONE, GST_TYPE_MOTION_FLOW);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK,
    GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (LOCO_VIDEO_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE (
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (LOCO_VIDEO_FORMATS)));

GType
gst_motion_flow_method_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    { GST_MOTION_FLOW_METHOD_BLOCK_MATCHING,
        "Block matching: SAD over square blocks, exhaustive search, sub-pixel step (the paper's)",
        "block-matching" },
    { GST_MOTION_FLOW_METHOD_DIS, "OpenCV dense inverse search, coarse to fine (larger motion)",
        "dis" },
    { 0, NULL, NULL },
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstMotionFlowMethod", values));
  return type;
}

GType
gst_motion_flow_search_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    { GST_MOTION_FLOW_SEARCH_EXHAUSTIVE,
        "Every displacement within search-range: the window's best match, exactly", "exhaustive" },
    { GST_MOTION_FLOW_SEARCH_COARSE_TO_FINE,
        "The whole window at half resolution, then a local search at full resolution "
        "(fewer displacements; may miss the exhaustive match)",
        "coarse-to-fine" },
    { 0, NULL, NULL },
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstMotionFlowSearch", values));
  return type;
}

static void gst_motion_flow_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec);
static void gst_motion_flow_get_property (
    GObject *object, guint prop_id, GValue *value, GParamSpec *pspec);
static void gst_motion_flow_finalize (GObject *object);
static gboolean gst_motion_flow_stop (GstBaseTransform *trans);
static gboolean gst_motion_flow_sink_event (GstBaseTransform *trans, GstEvent *event);
static gboolean gst_motion_flow_set_info (GstVideoFilter *filter, GstCaps *incaps,
    GstVideoInfo *in_info, GstCaps *outcaps, GstVideoInfo *out_info);
static GstFlowReturn gst_motion_flow_transform_frame_ip (
    GstVideoFilter *filter, GstVideoFrame *frame);

static void
gst_motion_flow_class_init (GstMotionFlowClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags flags =
      (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);

  gobject_class->set_property = gst_motion_flow_set_property;
  gobject_class->get_property = gst_motion_flow_get_property;
  gobject_class->finalize = gst_motion_flow_finalize;

  /**
   * GstMotionFlow:method:
   *
   * How flow is measured.
   */
  g_object_class_install_property (gobject_class, PROP_METHOD,
      g_param_spec_enum ("method", "Method",
          "Flow method: block-matching (the paper's) or dis (OpenCV dense inverse search, for "
          "larger motion)",
          GST_TYPE_MOTION_FLOW_METHOD, DEFAULT_PROP_METHOD, flags));
  /**
   * GstMotionFlow:block-size:
   *
   * Side of the matched blocks.
   */
  g_object_class_install_property (gobject_class, PROP_BLOCK_SIZE,
      g_param_spec_int ("block-size", "Block size",
          "Side in pixels of the blocks matched (odd, 3 to 15)", 3, 15, DEFAULT_PROP_BLOCK_SIZE,
          flags));
  /**
   * GstMotionFlow:search-range:
   *
   * Largest motion searched, per frame.
   */
  g_object_class_install_property (gobject_class, PROP_SEARCH_RANGE,
      g_param_spec_int ("search-range", "Search range",
          "Largest displacement in pixels searched in x and y between frames (block matching; "
          "also the context DIS gets); raise it for fast motion or low frame rates",
          1, 64, DEFAULT_PROP_SEARCH_RANGE, flags));
  /**
   * GstMotionFlow:search:
   *
   * Which displacements block matching tries (also where DIS falls back to block matching).
   * exhaustive: all (2 search-range + 1)^2 of the window. coarse-to-fine: the whole window on
   * both frames at half resolution (2 x 2 means, blocks of about the same extent), then per
   * sample descents at full resolution to the neighbouring displacement of least cost, from
   * twice that match, from the best of a 7 x 7 lattice over the window and from zero; the
   * lowest end wins. The contrast test (min-contrast) takes its mean over that lattice, an even
   * sample of the window.
   */
  g_object_class_install_property (gobject_class, PROP_SEARCH,
      g_param_spec_enum ("search", "Search",
          "Displacements block matching tries: exhaustive (every one within search-range) or "
          "coarse-to-fine (the whole window at half resolution, then a local search at full "
          "resolution: about 1.5x less motionflow time on vtest.avi, may miss the exhaustive "
          "match); default exhaustive",
          GST_TYPE_MOTION_FLOW_SEARCH, DEFAULT_PROP_SEARCH, flags));
  /**
   * GstMotionFlow:step:
   *
   * Distance between flow samples.
   */
  g_object_class_install_property (gobject_class, PROP_STEP,
      g_param_spec_int ("step", "Grid step",
          "Pixels between flow samples in x and y (1 = every pixel)", 1, 32, DEFAULT_PROP_STEP,
          flags));
  /**
   * GstMotionFlow:min-contrast:
   *
   * How distinct a match must be to count.
   */
  g_object_class_install_property (gobject_class, PROP_MIN_CONTRAST,
      g_param_spec_double ("min-contrast", "Minimum contrast",
          "A block match counts only if its cost is below the mean over the search window by "
          "this many grey levels per pixel (untextured blocks are left unmeasured)",
          0.0, 255.0, DEFAULT_PROP_MIN_CONTRAST, flags));
  /**
   * GstMotionFlow:show-flow:
   *
   * Draws the measured flow on the frame.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_FLOW,
      g_param_spec_boolean ("show-flow", "Show flow",
          "Draw the measured flow as arrows (four times their length) on the frame",
          DEFAULT_PROP_SHOW_FLOW, flags));

  /**
   * GstMotionFlow:legs-only:
   *
   * Measures only the part of each box that locomotiondecode compares.
   */
  g_object_class_install_property (gobject_class, PROP_LEGS_ONLY,
      g_param_spec_boolean ("legs-only", "Legs only",
          "Measure flow only in the lower part of each box, from 0.8 of the feet-to-head "
          "span above the feet (less 8 px) down: what locomotiondecode's leg templates read, "
          "so its decisions are the same (on vtest.avi and every bench scene, byte for byte) "
          "for less time; false: the whole box, head to feet",
          DEFAULT_PROP_LEGS_ONLY, flags));

  gst_element_class_set_static_metadata (element_class, "Optical flow of tracked people",
      "Filter/Analyzer/Video",
      "Measures optical flow on the foreground of each tracked person and attaches it as a "
      "flow meta",
      "gst-locomotion developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->stop = GST_DEBUG_FUNCPTR (gst_motion_flow_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_motion_flow_sink_event);
  trans_class->passthrough_on_same_caps = FALSE;
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_motion_flow_set_info);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_motion_flow_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_MOTION_FLOW_METHOD, (GstPluginAPIFlags)0);
  gst_type_mark_as_plugin_api (GST_TYPE_MOTION_FLOW_SEARCH, (GstPluginAPIFlags)0);
  GST_DEBUG_CATEGORY_INIT (gst_motion_flow_debug, "motionflow", 0, "Optical flow of tracks");
}

static void
gst_motion_flow_init (GstMotionFlow *self)
{
  self->priv = new GstMotionFlowPrivate ();
}

static void
gst_motion_flow_release_pool (GstMotionFlowPrivate *p)
{
  if (!p->pool)
    return;
  loco_buffer_pool_clear (&p->pool);
  p->pool_size = 0;
}

static void
gst_motion_flow_finalize (GObject *object)
{
  GstMotionFlow *self = GST_MOTION_FLOW (object);
  gst_motion_flow_release_pool (self->priv);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_motion_flow_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec)
{
  GstMotionFlow *self = GST_MOTION_FLOW (object);
  GstMotionFlowPrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_METHOD:
      p->method = (GstMotionFlowMethod)g_value_get_enum (value);
      break;
    case PROP_BLOCK_SIZE: {
      /* Blocks are centred on their sample: an even size becomes the next odd one. */
      p->block_size = g_value_get_int (value) | 1;
      break;
    }
    case PROP_SEARCH_RANGE:
      p->search_range = g_value_get_int (value);
      break;
    case PROP_SEARCH:
      p->search = (GstMotionFlowSearch)g_value_get_enum (value);
      break;
    case PROP_STEP:
      p->step = g_value_get_int (value);
      break;
    case PROP_MIN_CONTRAST:
      p->min_contrast = g_value_get_double (value);
      break;
    case PROP_SHOW_FLOW:
      p->show_flow = g_value_get_boolean (value);
      break;
    case PROP_LEGS_ONLY:
      p->legs_only = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  if (prop_id != PROP_SHOW_FLOW && prop_id != PROP_LEGS_ONLY)
    p->estimator_dirty = true;
  GST_OBJECT_UNLOCK (self);
}

static void
gst_motion_flow_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstMotionFlow *self = GST_MOTION_FLOW (object);
  GstMotionFlowPrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_METHOD:
      g_value_set_enum (value, p->method);
      break;
    case PROP_BLOCK_SIZE:
      g_value_set_int (value, p->block_size);
      break;
    case PROP_SEARCH_RANGE:
      g_value_set_int (value, p->search_range);
      break;
    case PROP_SEARCH:
      g_value_set_enum (value, p->search);
      break;
    case PROP_STEP:
      g_value_set_int (value, p->step);
      break;
    case PROP_MIN_CONTRAST:
      g_value_set_double (value, p->min_contrast);
      break;
    case PROP_SHOW_FLOW:
      g_value_set_boolean (value, p->show_flow);
      break;
    case PROP_LEGS_ONLY:
      g_value_set_boolean (value, p->legs_only);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static gboolean
gst_motion_flow_stop (GstBaseTransform *trans)
{
  GstMotionFlowPrivate *p = GST_MOTION_FLOW (trans)->priv;
  p->have_prev = false;
  p->warned_no_tracks = p->warned_no_mask = p->warned_fallback = false;
  gst_motion_flow_release_pool (p);
  return TRUE;
}

static gboolean
gst_motion_flow_sink_event (GstBaseTransform *trans, GstEvent *event)
{
  /* After a flushing seek the previous frame is not the previous frame any more. */
  if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP)
    GST_MOTION_FLOW (trans)->priv->have_prev = false;
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

static gboolean
gst_motion_flow_set_info (GstVideoFilter *filter, GstCaps *incaps, GstVideoInfo *in_info,
    GstCaps *outcaps, GstVideoInfo *out_info)
{
  (void)incaps;
  (void)outcaps;
  (void)out_info;
  (void)in_info;
  GST_MOTION_FLOW (filter)->priv->have_prev = false;
  return TRUE;
}

/* A buffer of at least size bytes for the flow data, from a pool that grows with the need. */
static GstBuffer *
gst_motion_flow_data_buffer (GstMotionFlowPrivate *p, gsize size)
{
  if (!p->pool || p->pool_size < size) {
    gst_motion_flow_release_pool (p);
    p->pool_size = MAX (size * 3 / 2, (gsize)4096);
    p->pool = loco_buffer_pool_new (p->pool_size, 2, "flow");
  }
  return loco_buffer_pool_acquire (p->pool, "flow");
}

static void
gst_motion_flow_draw (GstVideoFrame *frame, const std::vector<locomotion::FlowField> &fields)
{
  const GstVideoFormat fmt = GST_VIDEO_FRAME_FORMAT (frame);
  cv::Mat plane = loco_frame_plane (frame, 0);
  const bool rgb_order =
      fmt == GST_VIDEO_FORMAT_RGB || fmt == GST_VIDEO_FORMAT_RGBx || fmt == GST_VIDEO_FORMAT_RGBA;
  /* Yellow on colour formats, white on luma. */
  const cv::Scalar colour = plane.channels () == 1 ? cv::Scalar (255)
                            : rgb_order            ? cv::Scalar (255, 230, 0, 255)
                                                   : cv::Scalar (0, 230, 255, 255);
  for (const auto &f : fields) {
    /* About one arrow every 8 pixels. */
    const int every = std::max (1, 8 / f.step);
    for (int r = 0; r < f.rows; r += every)
      for (int c = 0; c < f.cols; c += every) {
        const size_t i = size_t (r) * f.cols + c;
        if (!f.valid[i])
          continue;
        const cv::Point2f p (f.region.x + c * f.step, f.region.y + r * f.step);
        cv::arrowedLine (plane, p - 4.0f * f.vectors[i], p, colour, 1, cv::LINE_AA, 0, 0.3);
      }
  }
}

static GstFlowReturn
gst_motion_flow_transform_frame_ip (GstVideoFilter *filter, GstVideoFrame *frame)
{
  GstMotionFlow *self = GST_MOTION_FLOW (filter);
  GstMotionFlowPrivate *p = self->priv;
  GstBuffer *buffer = frame->buffer;

  GstLocoTrackMeta *tracks = gst_buffer_get_loco_track_meta (buffer);
  if (!tracks) {
    if (!p->warned_no_tracks) {
      GST_ELEMENT_WARNING (self, STREAM, FAILED, ("motionflow got frames without tracks."),
          ("No GstLocoTrackMeta on the buffer: put humantrack (after bgsub) before motionflow. "
           "Frames pass on without flow."));
      p->warned_no_tracks = true;
    }
    p->have_prev = false;
    return GST_FLOW_OK;
  }
  GstLocoMaskMeta *mask_meta = gst_buffer_get_loco_mask_meta (buffer);
  if (!mask_meta && !p->warned_no_mask) {
    GST_ELEMENT_WARNING (self, STREAM, FAILED, ("motionflow got frames without a foreground mask."),
        ("No GstLocoMaskMeta on the buffer: put bgsub upstream to keep flow to the foreground. "
         "Flow is measured on every pixel of each track's box."));
    p->warned_no_mask = true;
  }

  GstBuffer *data = NULL;
  try {
    GST_OBJECT_LOCK (self);
    locomotion::FlowParams params;
    params.method = p->method == GST_MOTION_FLOW_METHOD_DIS ? locomotion::FlowMethod::Dis
                                                            : locomotion::FlowMethod::BlockMatching;
    params.block_size = p->block_size;
    params.search_range = p->search_range;
    params.search = p->search == GST_MOTION_FLOW_SEARCH_COARSE_TO_FINE
                        ? locomotion::FlowSearch::CoarseToFine
                        : locomotion::FlowSearch::Exhaustive;
    params.step = p->step;
    params.min_contrast = p->min_contrast;
    const bool rebuild = p->estimator_dirty;
    p->estimator_dirty = false;
    const bool show = p->show_flow;
    const bool legs_only = p->legs_only;
    GST_OBJECT_UNLOCK (self);
    if (rebuild)
      p->estimators.clear ();
    /* Throws here, in this thread, for bad settings. */
    if (p->estimators.empty ())
      p->estimators.push_back (std::make_unique<locomotion::FlowEstimator> (params));
    while (p->estimators.size () < tracks->n_tracks)
      p->estimators.push_back (std::make_unique<locomotion::FlowEstimator> (params));

    const cv::Size size (GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame));
    const cv::Mat &gray = p->converter.to_gray (frame, size);
    if (p->prev.size () != size)
      p->have_prev = false;
    /* Frames missing since the previous one: no flow across the gap. */
    if (p->have_prev &&
        (GST_BUFFER_IS_DISCONT (buffer) ||
            loco_frames_missing (p->prev_pts, GST_BUFFER_PTS (buffer), &frame->info) > 0)) {
      GST_DEBUG_OBJECT (self, "frames missing before %" GST_TIME_FORMAT ": no flow",
          GST_TIME_ARGS (GST_BUFFER_PTS (buffer)));
      p->have_prev = false;
    }

    p->fields.resize (tracks->n_tracks);
    p->meta_fields.clear ();
    if (p->have_prev && tracks->n_tracks > 0) {
      GstMapInfo mask_map = GST_MAP_INFO_INIT;
      cv::Mat mask;
      double mask_scale = 1.0;
      if (mask_meta && gst_buffer_map (mask_meta->mask, &mask_map, GST_MAP_READ)) {
        mask = cv::Mat (mask_meta->mask_height, mask_meta->mask_width, CV_8UC1, mask_map.data,
            mask_meta->mask_stride);
        mask_scale = (double)mask_meta->mask_width / mask_meta->frame_width;
      }
      p->boxes.resize (tracks->n_tracks);
      for (guint i = 0; i < tracks->n_tracks; i++) {
        const GstLocoTrack &t = tracks->tracks[i];
        p->boxes[i] = loco_track_box (t);
        if (legs_only)
          p->boxes[i] = locomotion::legs_region (p->boxes[i], t.foot_y, t.head_y, params.step);
      }
      /* Tracks in parallel (OpenCV's thread pool; one track: this thread). Errors are kept per
       * track and the first one thrown here. */
      p->errors.assign (tracks->n_tracks, std::string ());
      const cv::Mat &prev = p->prev;
      cv::parallel_for_ (cv::Range (0, (int)tracks->n_tracks), [&] (const cv::Range &range) {
        for (int i = range.start; i < range.end; i++) {
          try {
            p->estimators[i]->compute (prev, gray, p->boxes[i], p->fields[i], mask, mask_scale);
          } catch (const std::exception &e) {
            p->errors[i] = e.what ();
          }
        }
      });
      for (guint i = 0; i < tracks->n_tracks; i++) {
        if (!p->errors[i].empty ()) {
          if (mask_map.memory)
            gst_buffer_unmap (mask_meta->mask, &mask_map);
          throw std::runtime_error (p->errors[i]);
        }
        const GstLocoTrack &t = tracks->tracks[i];
        if (p->fields[i].method != params.method && !p->warned_fallback) {
          GST_ELEMENT_WARNING (self, STREAM, FAILED,
              ("motionflow measured some tracks by block matching instead of DIS."),
              ("The frame (%dx%d) is too small for DIS's pyramid around track %u.", size.width,
                  size.height, t.tracking_id));
          p->warned_fallback = true;
        }
      }
      if (mask_map.memory)
        gst_buffer_unmap (mask_meta->mask, &mask_map);
    } else {
      for (auto &f : p->fields)
        f = locomotion::FlowField ();
    }
    gray.copyTo (p->prev);
    p->have_prev = true;
    p->prev_pts = GST_BUFFER_PTS (buffer);

    const gsize total = loco_flow_fields_data_size (p->fields);
    if (total > 0) {
      data = gst_motion_flow_data_buffer (p, total);
      GstMapInfo map;
      if (!gst_buffer_map (data, &map, GST_MAP_WRITE))
        throw std::runtime_error ("could not map a flow buffer");
      p->ids.resize (tracks->n_tracks);
      for (guint i = 0; i < tracks->n_tracks; i++)
        p->ids[i] = tracks->tracks[i].tracking_id;
      const gsize offset = loco_flow_fields_to_meta (p->fields, p->ids, map.data, p->meta_fields);
      gst_buffer_unmap (data, &map);
      gst_buffer_resize (data, 0, offset);
    }
    gst_buffer_add_loco_flow_meta (buffer, p->meta_fields.data (), p->meta_fields.size (), data);
    if (data)
      gst_buffer_unref (data);
    if (show)
      gst_motion_flow_draw (frame, p->fields);
  } catch (const std::exception &e) {
    if (data)
      gst_buffer_unref (data);
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Optical flow failed: %s", e.what ()),
        ("On a %dx%d %s frame with %u tracks. Check the properties and that humantrack comes "
         "before motionflow; if both are sound, report this with the pipeline and "
         "GST_DEBUG=motionflow:5.",
            GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame),
            GST_VIDEO_INFO_NAME (&frame->info), tracks->n_tracks));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}
