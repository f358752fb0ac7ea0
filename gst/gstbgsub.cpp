// SPDX-License-Identifier: LGPL-2.1-or-later
/* gst-locomotion: statistical background subtraction
 * Copyright (C) 2026 gst-locomotion developers
 *
 * This library is free software; you can redistribute it and/or modify it under the terms of the
 * GNU Library General Public License as published by the Free Software Foundation; either
 * version 2 of the License, or (at your option) any later version.
 */

/**
 * SECTION:element-bgsub
 * @title: bgsub
 *
 * Statistical background subtraction (OpenCV's MOG2 or KNN) with shadow suppression: the first
 * step of the locomotion chain. Each frame passes on unchanged, carrying a #GstLocoMaskMeta: the
 * foreground mask (shadows are not foreground) and its connected regions (blobs) in frame pixels.
 * `humantrack` reads it.
 *
 * The model restarts when the frame size changes, between gray and colour formats, and on a
 * flushing seek; another colour format of the same frames keeps it.
 *
 * When `humantrack` follows, it tells bgsub (by an upstream event) where the people it tracks
 * are, and bgsub does not learn those regions into the background: a person who stops stays
 * foreground for as long as they stand, instead of fading into the background within seconds.
 *
 * In a live pipeline that falls behind, bgsub answers QoS (#GstBaseTransform:qos, on by
 * default): a frame that would reach the sink late is dropped before the chain works on it,
 * with a QoS message, and the next frame is marked a discontinuity. `motionflow` measures no
 * flow across the gap, and `locomotiondecode` decodes through the missing frames, so that the
 * frames that come keep their numbers and the phase moves on. qos=false analyses every frame
 * however late.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 filesrc location=/usr/share/doc/opencv-doc/examples/data/vtest.avi ! \
 *     decodebin ! videoconvert ! bgsub show-mask=true ! videoconvert ! x264enc ! mp4mux ! \
 *     filesink location=mask.mp4
 * ]| writes a video of the foreground mask: moving people white, their shadows grey, the rest
 * black.
 */

#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstbgsub.h"
#include "gstlococonvert.h"
#include "gstlocoevents.h"
#include "gstlocoframe.h"
#include "gstlocopool.h"

#include <gst/locomotion/locomotion.h>
#include <locomotion/background.hpp>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_bg_sub_debug);
#define GST_CAT_DEFAULT gst_bg_sub_debug

enum {
  PROP_0,
  PROP_METHOD,
  PROP_HISTORY,
  PROP_VAR_THRESHOLD,
  PROP_LEARNING_RATE,
  PROP_DETECT_SHADOWS,
  PROP_SHADOW_THRESHOLD,
  PROP_SHADOW_CORRELATION,
  PROP_SHADOW_WINDOW,
  PROP_SHADOW_TEXTURE,
  PROP_SCALE,
  PROP_MORPH_SIZE,
  PROP_MIN_BLOB_AREA,
  PROP_SHOW_MASK,
  PROP_IN_PLACE_TIME,
  PROP_FIT_CLEANUP,
  PROP_UPRIGHT_SHADOW,
};

typedef enum {
  GST_BG_SUB_METHOD_MOG2,
  GST_BG_SUB_METHOD_KNN,
} GstBgSubMethod;

#define DEFAULT_PROP_METHOD GST_BG_SUB_METHOD_MOG2
#define DEFAULT_PROP_HISTORY 500
#define DEFAULT_PROP_VAR_THRESHOLD 16.0
#define DEFAULT_PROP_LEARNING_RATE -1.0
#define DEFAULT_PROP_DETECT_SHADOWS TRUE
#define DEFAULT_PROP_SHADOW_THRESHOLD 0.5
#define DEFAULT_PROP_SHADOW_CORRELATION 0.4
#define DEFAULT_PROP_SHADOW_WINDOW 5
#define DEFAULT_PROP_SHADOW_TEXTURE 6.0
#define DEFAULT_PROP_SCALE 1.0
#define DEFAULT_PROP_MORPH_SIZE 3
#define DEFAULT_PROP_MIN_BLOB_AREA 100
#define DEFAULT_PROP_SHOW_MASK FALSE
#define DEFAULT_PROP_IN_PLACE_TIME 0.0
#define DEFAULT_PROP_FIT_CLEANUP TRUE
#define DEFAULT_PROP_UPRIGHT_SHADOW 0.5
/* The frame rate in-place-time is counted at when the caps carry none. */
#define IN_PLACE_DEFAULT_FPS 25.0

/* Smallest side in pixels a frame reduced by scale may keep. People 40 to 65 px tall in a
 * 320x240 view were tracked from their first second at 160x120 (as 640x480 frames at 0.25 are),
 * found late and lost at 106x80, and two people crossing not at all at 80x60 or less: there
 * they are a few mask pixels wide. */
#define MIN_WORK_SIDE 120

/* C++ state, made with new in init and deleted in finalize. */
struct GstBgSubPrivate {
  /* Properties (under the object lock). */
  GstBgSubMethod method = DEFAULT_PROP_METHOD;
  int history = DEFAULT_PROP_HISTORY;
  double var_threshold = DEFAULT_PROP_VAR_THRESHOLD;
  double learning_rate = DEFAULT_PROP_LEARNING_RATE;
  bool detect_shadows = DEFAULT_PROP_DETECT_SHADOWS;
  double shadow_threshold = DEFAULT_PROP_SHADOW_THRESHOLD;
  double shadow_correlation = DEFAULT_PROP_SHADOW_CORRELATION;
  int shadow_window = DEFAULT_PROP_SHADOW_WINDOW;
  double shadow_texture = DEFAULT_PROP_SHADOW_TEXTURE;
  double scale = DEFAULT_PROP_SCALE;
  int morph_size = DEFAULT_PROP_MORPH_SIZE;
  int min_blob_area = DEFAULT_PROP_MIN_BLOB_AREA;
  bool show_mask = DEFAULT_PROP_SHOW_MASK;
  double in_place_time = DEFAULT_PROP_IN_PLACE_TIME;
  bool fit_cleanup = DEFAULT_PROP_FIT_CLEANUP;
  double upright_shadow = DEFAULT_PROP_UPRIGHT_SHADOW;
  /* A property that shapes the model changed: rebuild it at the next frame. */
  bool model_dirty = true;
  /* learning-rate, morph-size, min-blob-area, in-place-time, fit-cleanup or upright-shadow
   * changed: apply without a restart. */
  bool tuning_dirty = false;
  /* The negotiated frame size, so that a scale too small for it is refused when set, and
   * whether frames are gray (the model sees one channel then, three otherwise). */
  cv::Size frame_size;
  bool frame_gray = false;
  double frame_rate = IN_PLACE_DEFAULT_FPS; /* of the caps, for in-place-time */

  /* Streaming state. */
  std::unique_ptr<locomotion::BackgroundSubtractor> model;
  cv::Size work_size;
  GstBufferPool *mask_pool = nullptr;
  guint mask_stride = 0;
  LocoFrameConverter converter;
  std::vector<locomotion::Blob> blobs;
  std::vector<GstLocoBlob> meta_blobs;
  cv::Mat show_scratch;
  /* Where humantrack downstream says people are (frame pixels of hold_size frames), under the
   * object lock; and their copy in processed pixels for the streaming thread. */
  std::vector<cv::Rect> hold;
  cv::Size hold_size;
  std::vector<cv::Rect> held_work;
  /* The streaming thread's copy of hold (taken under the lock, used outside it). */
  std::vector<cv::Rect> hold_copy;
  /* humantrack's person heights per frame row (see loco_person_heights_event_new), under the
   * object lock, and whether the model has not had them yet; the
   * streaming thread's copy, and the same per processed row in processed pixels. */
  std::vector<double> person_heights;
  bool heights_dirty = false;
  std::vector<double> heights_copy;
  std::vector<float> heights_work;
};

struct _GstBgSub {
  GstVideoFilter parent;
  GstBgSubPrivate *priv;
};

#define gst_bg_sub_parent_class parent_class
G_DEFINE_TYPE (GstBgSub, gst_bg_sub, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE (bgsub, "bgsub", GST_RANK_NONE, GST_TYPE_BG_SUB);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink", GST_PAD_SINK,
    GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (LOCO_VIDEO_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE (
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (LOCO_VIDEO_FORMATS)));

GType
gst_bg_sub_method_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    { GST_BG_SUB_METHOD_MOG2, "Gaussian mixture per pixel (Zivkovic 2004, OpenCV MOG2)", "mog2" },
    { GST_BG_SUB_METHOD_KNN, "K nearest neighbours per pixel (Zivkovic 2006, OpenCV KNN)", "knn" },
    { 0, NULL, NULL },
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstBgSubMethod", values));
  return type;
}

static void gst_bg_sub_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec);
static void gst_bg_sub_get_property (
    GObject *object, guint prop_id, GValue *value, GParamSpec *pspec);
static void gst_bg_sub_finalize (GObject *object);
static gboolean gst_bg_sub_stop (GstBaseTransform *trans);
static gboolean gst_bg_sub_sink_event (GstBaseTransform *trans, GstEvent *event);
static gboolean gst_bg_sub_src_event (GstBaseTransform *trans, GstEvent *event);
static gboolean gst_bg_sub_set_info (GstVideoFilter *filter, GstCaps *incaps, GstVideoInfo *in_info,
    GstCaps *outcaps, GstVideoInfo *out_info);
static GstFlowReturn gst_bg_sub_transform_frame_ip (GstVideoFilter *filter, GstVideoFrame *frame);

static void
gst_bg_sub_class_init (GstBgSubClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags flags =
      (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);

  gobject_class->set_property = gst_bg_sub_set_property;
  gobject_class->get_property = gst_bg_sub_get_property;
  gobject_class->finalize = gst_bg_sub_finalize;

  /**
   * GstBgSub:method:
   *
   * The per-pixel background model. Changing it restarts the model.
   */
  g_object_class_install_property (gobject_class, PROP_METHOD,
      g_param_spec_enum ("method", "Method",
          "Background model: mog2 (Gaussian mixture) or knn (nearest neighbours); changing it "
          "restarts the model",
          GST_TYPE_BG_SUB_METHOD, DEFAULT_PROP_METHOD, flags));
  /**
   * GstBgSub:history:
   *
   * How many frames the model remembers; with automatic learning rate a still object joins the
   * background after about this many frames.
   */
  g_object_class_install_property (gobject_class, PROP_HISTORY,
      g_param_spec_int ("history", "History",
          "Frames the background model remembers (restarts the model)", 1, G_MAXINT,
          DEFAULT_PROP_HISTORY, flags));
  /**
   * GstBgSub:var-threshold:
   *
   * Decision threshold: squared Mahalanobis distance for mog2 (OpenCV default 16), squared
   * distance for knn (OpenCV default 400).
   */
  g_object_class_install_property (gobject_class, PROP_VAR_THRESHOLD,
      g_param_spec_double ("var-threshold", "Variance threshold",
          "How far a pixel must be from the background model to be foreground: squared "
          "Mahalanobis distance for mog2 (try 16), squared distance for knn (try 400); "
          "restarts the model",
          0.01, G_MAXDOUBLE, DEFAULT_PROP_VAR_THRESHOLD, flags));
  /**
   * GstBgSub:learning-rate:
   *
   * How fast the background adapts per frame.
   */
  g_object_class_install_property (gobject_class, PROP_LEARNING_RATE,
      g_param_spec_double ("learning-rate", "Learning rate",
          "How fast the background adapts, per frame: -1 automatic (1 / min(frames, history)), "
          "0 frozen, 1 only the last frame; takes effect without a restart",
          -1.0, 1.0, DEFAULT_PROP_LEARNING_RATE, flags));
  /**
   * GstBgSub:detect-shadows:
   *
   * Detects shadows (darker pixels of unchanged colour) and leaves them out of the foreground.
   */
  g_object_class_install_property (gobject_class, PROP_DETECT_SHADOWS,
      g_param_spec_boolean ("detect-shadows", "Detect shadows",
          "Detect cast shadows and keep them out of the foreground (restarts the model)",
          DEFAULT_PROP_DETECT_SHADOWS, flags));
  /**
   * GstBgSub:shadow-threshold:
   *
   * How much darker than the background a shadow may be.
   */
  g_object_class_install_property (gobject_class, PROP_SHADOW_THRESHOLD,
      g_param_spec_double ("shadow-threshold", "Shadow threshold",
          "A pixel of the background's colour darker by a factor between this and 1 is shadow "
          "(OpenCV's tau); raise it (e.g. 0.7) when dark clothes on a light ground are taken "
          "for shadow; restarts the model",
          0.01, 0.99, DEFAULT_PROP_SHADOW_THRESHOLD, flags));
  /**
   * GstBgSub:shadow-correlation:
   *
   * A cast shadow darkens the ground but leaves its texture visible; grey clothes of the
   * ground's colour hide it. A pixel MOG2/KNN takes for shadow stays shadow only where the frame
   * around it correlates with the background at least this much.
   */
  g_object_class_install_property (gobject_class, PROP_SHADOW_CORRELATION,
      g_param_spec_double ("shadow-correlation", "Shadow texture correlation",
          "A pixel taken for shadow is foreground when, in the shadow-window square around it, "
          "the frame correlates (normalised cross-correlation of gray levels) with the "
          "background by less than this: it hides the ground's texture, as clothes do and a "
          "shadow does not; 0 turns the test off; restarts the model",
          0.0, 1.0, DEFAULT_PROP_SHADOW_CORRELATION, flags));
  /**
   * GstBgSub:shadow-window:
   *
   * Side of the square in which shadow-correlation compares frame and background.
   */
  g_object_class_install_property (gobject_class, PROP_SHADOW_WINDOW,
      g_param_spec_int ("shadow-window", "Shadow texture window",
          "Side in processed pixels of the square in which shadow-correlation compares (odd; an "
          "even value is rounded up) "
          "the frame with the background; restarts the model",
          3, 31, DEFAULT_PROP_SHADOW_WINDOW, flags));
  /**
   * GstBgSub:shadow-texture:
   *
   * How much texture the ground needs before shadow-correlation can tell shadow from cloth.
   */
  g_object_class_install_property (gobject_class, PROP_SHADOW_TEXTURE,
      g_param_spec_double ("shadow-texture", "Shadow minimum texture",
          "Standard deviation of the background's gray levels in the shadow-window square "
          "below which the ground is too flat for shadow-correlation: such pixels stay shadow; "
          "restarts the model",
          0.0, 255.0, DEFAULT_PROP_SHADOW_TEXTURE, flags));
  /**
   * GstBgSub:scale:
   *
   * Processes a reduced copy of each frame, for speed; the meta's mask covers the whole frame
   * and its blobs are in full-frame pixels.
   */
  g_object_class_install_property (gobject_class, PROP_SCALE,
      g_param_spec_double ("scale", "Scale",
          "Process frames at this fraction of their size, for speed (0.5 = a quarter of the "
          "pixels); the mask meta still covers the full frame; the reduced frame's smaller side "
          "must keep at least 120 pixels (320x240: scale 0.5 or more; 640x480: 0.25), else "
          "people are too few pixels to find (an error at negotiation; in PLAYING a warning and "
          "the scale in use is kept); "
          "restarts the model",
          0.05, 1.0, DEFAULT_PROP_SCALE, flags));
  /**
   * GstBgSub:morph-size:
   *
   * Size of the morphological opening and closing that remove speckle and fill holes.
   */
  g_object_class_install_property (gobject_class, PROP_MORPH_SIZE,
      g_param_spec_int ("morph-size", "Morphology size",
          "Side in processed pixels of the elliptic element for opening then closing the mask "
          "(removes speckle, fills small holes); 0 disables the clean-up",
          0, 31, DEFAULT_PROP_MORPH_SIZE, flags));
  /**
   * GstBgSub:min-blob-area:
   *
   * Foreground regions smaller than this are dropped from the mask and the blob list.
   */
  g_object_class_install_property (gobject_class, PROP_MIN_BLOB_AREA,
      g_param_spec_int ("min-blob-area", "Minimum blob area",
          "Foreground regions of fewer full-frame pixels than this are removed from the mask and "
          "not listed as blobs",
          0, G_MAXINT, DEFAULT_PROP_MIN_BLOB_AREA, flags));
  /**
   * GstBgSub:show-mask:
   *
   * Replaces the picture with the mask, for debugging and demos.
   */
  g_object_class_install_property (gobject_class, PROP_SHOW_MASK,
      g_param_spec_boolean ("show-mask", "Show mask",
          "Replace the output picture with the mask: foreground white, shadows grey, background "
          "black (the meta is attached either way)",
          DEFAULT_PROP_SHOW_MASK, flags));
  /**
   * GstBgSub:in-place-time:
   *
   * Keeps people who move on the spot from the first frame on (a treadmill, running in place)
   * in the mask. The background model learns such a person into the background: their body
   * never uncovers the ground behind it, and their limbs' pixels alternate between colours the
   * mixture learns. With this set, a place where the pixels keep changing (in at least a fifth
   * of the frames, over a window of this length) for this long is added to the mask as one
   * filled region. Off by default: a person walking straight towards or away from the camera
   * also stays on nearly the same pixels, and a place stays active for a while after a walker
   * left it.
   */
  g_object_class_install_property (gobject_class, PROP_IN_PLACE_TIME,
      g_param_spec_double ("in-place-time", "In-place time",
          "Seconds a place must keep moving on the spot (treadmill, running in place) before "
          "it is added to the mask as a person the background model cannot see (they were there "
          "from the first frame); 0 turns this off; try 1 for treadmill footage, with "
          "locomotiondecode speed-prior=false; counted at the caps' frame rate (25 fps when "
          "they have none); takes effect without a restart of the model",
          0.0, 60.0, DEFAULT_PROP_IN_PLACE_TIME, flags));
  /**
   * GstBgSub:fit-cleanup:
   *
   * Fits the mask's clean-up to the size of the people where humantrack, right after, says
   * how tall the shortest person it accepts is on each row (from its camera), by the row of
   * each region's bottom (where its feet would be). A leg is about a twelfth of a stature
   * wide: a region whose person there is shorter than 12 times morph-size (36 px at 3) is
   * neither opened nor closed, which would erase the legs of a far person 25 px tall and
   * break them up; it is kept from a twentieth of the square of that height up (a fifth of
   * such a person's box, a head or a leg), where that is less than min-blob-area. Rows where
   * that person is shorter than 16 px (near the horizon) keep the usual clean-up: what would
   * be kept there is noise-sized. Without humantrack, or off, the clean-up is the same
   * everywhere.
   */
  g_object_class_install_property (gobject_class, PROP_FIT_CLEANUP,
      g_param_spec_boolean ("fit-cleanup", "Fit clean-up to people",
          "Fit morph-size and min-blob-area to the image height of the shortest person at "
          "each region's bottom row, as humantrack downstream gives it from its camera: where "
          "that person is 16 px or more but shorter than 12 times morph-size, the region is "
          "not opened or closed (thin legs of far people stay) and needs only a fifth of that "
          "person's box (0.05 times the height squared) when that is below min-blob-area; no "
          "effect without humantrack",
          DEFAULT_PROP_FIT_CLEANUP, flags));
  /**
   * GstBgSub:upright-shadow:
   *
   * A cast shadow lies on the ground, which the camera foreshortens (a shadow 0.5 m deep
   * 34 m away is 2 px tall where the person casting it is 27 px), while a dark figure in
   * blurred video, its texture lost, passes the model's shadow test from head to feet and
   * would be dropped with the shadows. Where humantrack, right after, says how tall the
   * shortest person it accepts is on each row, a vertical run of the mask (shadow or
   * foreground, with gaps of up to a tenth of that height) whose length and whose shadow
   * pixels alone each reach this fraction of that person's height at the run's bottom is
   * taken for a person: its shadow pixels are foreground, but for the bottom 0.15 of that
   * height (where the cast shadow's blurred edge reaches below the feet). Applied where that
   * person is 16 to 36 px tall: larger people keep their texture, which shadow-correlation
   * reads.
   */
  g_object_class_install_property (gobject_class, PROP_UPRIGHT_SHADOW,
      g_param_spec_double ("upright-shadow", "Upright shadow",
          "Shadow standing upright is a person: a vertical run of mask whose length and whose "
          "shadow pixels each reach this fraction of the shortest person's image height at its "
          "bottom row (as humantrack downstream gives it from its camera; applied where that "
          "person is 16 to 36 px tall) is foreground; 0 turns it off; no effect without "
          "humantrack or with detect-shadows=false",
          0.0, 1.0, DEFAULT_PROP_UPRIGHT_SHADOW, flags));

  gst_element_class_set_static_metadata (element_class, "Background subtraction",
      "Filter/Analyzer/Video",
      "Finds the moving foreground by statistical background subtraction, shadows suppressed, "
      "and attaches it as a mask meta",
      "gst-locomotion developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->stop = GST_DEBUG_FUNCPTR (gst_bg_sub_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_bg_sub_sink_event);
  trans_class->src_event = GST_DEBUG_FUNCPTR (gst_bg_sub_src_event);
  /* Always in place, never passthrough: the meta is added to the buffer. */
  trans_class->passthrough_on_same_caps = FALSE;
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_bg_sub_set_info);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR (gst_bg_sub_transform_frame_ip);

  gst_type_mark_as_plugin_api (GST_TYPE_BG_SUB_METHOD, (GstPluginAPIFlags)0);
  GST_DEBUG_CATEGORY_INIT (gst_bg_sub_debug, "bgsub", 0, "Background subtraction");
}

static void
gst_bg_sub_init (GstBgSub *self)
{
  self->priv = new GstBgSubPrivate ();
  /* The first element of the chain answers QoS: a frame already late for the sink is dropped
   * here, before any element spends time on it (see the section above). */
  gst_base_transform_set_qos_enabled (GST_BASE_TRANSFORM (self), TRUE);
}

static void
gst_bg_sub_finalize (GObject *object)
{
  GstBgSub *self = GST_BG_SUB (object);
  loco_buffer_pool_clear (&self->priv->mask_pool);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static cv::Size gst_bg_sub_work_size (cv::Size frame, double scale);
static bool gst_bg_sub_scale_fits (cv::Size frame, double scale);
static double gst_bg_sub_min_scale (cv::Size frame);

static void
gst_bg_sub_set_property (GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec)
{
  GstBgSub *self = GST_BG_SUB (object);
  GstBgSubPrivate *p = self->priv;
  /* A scale too small for the frames flowing is refused (said once the lock is released). */
  double refused_scale = 0, kept_scale = 0;
  cv::Size refused_for;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_METHOD:
      p->method = (GstBgSubMethod)g_value_get_enum (value);
      p->model_dirty = true;
      break;
    case PROP_HISTORY:
      p->history = g_value_get_int (value);
      p->model_dirty = true;
      break;
    case PROP_VAR_THRESHOLD:
      p->var_threshold = g_value_get_double (value);
      p->model_dirty = true;
      break;
    case PROP_LEARNING_RATE:
      /* The automatic rate is any negative value. */
      p->learning_rate = g_value_get_double (value);
      p->tuning_dirty = true;
      break;
    case PROP_DETECT_SHADOWS:
      p->detect_shadows = g_value_get_boolean (value);
      p->model_dirty = true;
      break;
    case PROP_SHADOW_THRESHOLD:
      p->shadow_threshold = g_value_get_double (value);
      p->model_dirty = true;
      break;
    case PROP_SHADOW_CORRELATION:
      p->shadow_correlation = g_value_get_double (value);
      p->model_dirty = true;
      break;
    case PROP_SHADOW_WINDOW:
      /* The window is centred on its pixel: an even side is rounded up. */
      p->shadow_window = g_value_get_int (value) | 1;
      p->model_dirty = true;
      break;
    case PROP_SHADOW_TEXTURE:
      p->shadow_texture = g_value_get_double (value);
      p->model_dirty = true;
      break;
    case PROP_SCALE: {
      const double scale = g_value_get_double (value);
      if (p->frame_size.width > 0 && !gst_bg_sub_scale_fits (p->frame_size, scale)) {
        refused_scale = scale;
        kept_scale = p->scale;
        refused_for = p->frame_size;
        break;
      }
      p->scale = scale;
      p->model_dirty = true;
      break;
    }
    case PROP_MORPH_SIZE:
      p->morph_size = g_value_get_int (value);
      p->tuning_dirty = true;
      break;
    case PROP_MIN_BLOB_AREA:
      p->min_blob_area = g_value_get_int (value);
      p->tuning_dirty = true;
      break;
    case PROP_SHOW_MASK:
      p->show_mask = g_value_get_boolean (value);
      break;
    case PROP_IN_PLACE_TIME:
      p->in_place_time = g_value_get_double (value);
      p->tuning_dirty = true;
      break;
    case PROP_FIT_CLEANUP:
      p->fit_cleanup = g_value_get_boolean (value);
      p->tuning_dirty = true;
      break;
    case PROP_UPRIGHT_SHADOW:
      p->upright_shadow = g_value_get_double (value);
      p->tuning_dirty = true;
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
  if (refused_scale > 0) {
    const cv::Size work = gst_bg_sub_work_size (refused_for, refused_scale);
    GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
        ("bgsub scale=%g is too small for %dx%d frames; scale %g stays in use.", refused_scale,
            refused_for.width, refused_for.height, kept_scale),
        ("It would process them at %dx%d pixels, where a person is a few pixels tall and "
         "nothing is found; the smaller side needs at least %d pixels. Set scale=%.2f or more.",
            work.width, work.height, MIN_WORK_SIDE, gst_bg_sub_min_scale (refused_for)));
  }
}

static void
gst_bg_sub_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstBgSub *self = GST_BG_SUB (object);
  GstBgSubPrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_METHOD:
      g_value_set_enum (value, p->method);
      break;
    case PROP_HISTORY:
      g_value_set_int (value, p->history);
      break;
    case PROP_VAR_THRESHOLD:
      g_value_set_double (value, p->var_threshold);
      break;
    case PROP_LEARNING_RATE:
      g_value_set_double (value, p->learning_rate);
      break;
    case PROP_DETECT_SHADOWS:
      g_value_set_boolean (value, p->detect_shadows);
      break;
    case PROP_SHADOW_THRESHOLD:
      g_value_set_double (value, p->shadow_threshold);
      break;
    case PROP_SHADOW_CORRELATION:
      g_value_set_double (value, p->shadow_correlation);
      break;
    case PROP_SHADOW_WINDOW:
      g_value_set_int (value, p->shadow_window);
      break;
    case PROP_SHADOW_TEXTURE:
      g_value_set_double (value, p->shadow_texture);
      break;
    case PROP_SCALE:
      g_value_set_double (value, p->scale);
      break;
    case PROP_MORPH_SIZE:
      g_value_set_int (value, p->morph_size);
      break;
    case PROP_MIN_BLOB_AREA:
      g_value_set_int (value, p->min_blob_area);
      break;
    case PROP_SHOW_MASK:
      g_value_set_boolean (value, p->show_mask);
      break;
    case PROP_IN_PLACE_TIME:
      g_value_set_double (value, p->in_place_time);
      break;
    case PROP_FIT_CLEANUP:
      g_value_set_boolean (value, p->fit_cleanup);
      break;
    case PROP_UPRIGHT_SHADOW:
      g_value_set_double (value, p->upright_shadow);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static gboolean
gst_bg_sub_stop (GstBaseTransform *trans)
{
  GstBgSub *self = GST_BG_SUB (trans);
  self->priv->model.reset ();
  GST_OBJECT_LOCK (self);
  self->priv->hold.clear ();
  self->priv->hold_size = cv::Size ();
  self->priv->person_heights.clear ();
  self->priv->heights_dirty = true;
  self->priv->frame_size = cv::Size ();
  GST_OBJECT_UNLOCK (self);
  loco_buffer_pool_clear (&self->priv->mask_pool);
  return TRUE;
}

static gboolean
gst_bg_sub_sink_event (GstBaseTransform *trans, GstEvent *event)
{
  GstBgSub *self = GST_BG_SUB (trans);
  /* After a flushing seek the scene may be anywhere: learn it again. */
  if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP) {
    GST_OBJECT_LOCK (self);
    self->priv->model_dirty = true;
    GST_OBJECT_UNLOCK (self);
  }
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

/* humantrack's list of people not to learn into the background; kept until the next one. */
static gboolean
gst_bg_sub_src_event (GstBaseTransform *trans, GstEvent *event)
{
  GstBgSub *self = GST_BG_SUB (trans);
  std::vector<cv::Rect> regions;
  int w = 0, h = 0;
  if (loco_hold_regions_event_parse (event, regions, w, h)) {
    GST_LOG_OBJECT (self, "holding %zu regions", regions.size ());
    GST_OBJECT_LOCK (self);
    self->priv->hold.swap (regions);
    self->priv->hold_size = cv::Size (w, h);
    GST_OBJECT_UNLOCK (self);
    gst_event_unref (event);
    return TRUE;
  }
  std::vector<double> heights;
  if (loco_person_heights_event_parse (event, heights)) {
    GST_DEBUG_OBJECT (self, "person heights for %zu rows", heights.size ());
    GST_OBJECT_LOCK (self);
    self->priv->person_heights.swap (heights);
    self->priv->heights_dirty = true;
    GST_OBJECT_UNLOCK (self);
    gst_event_unref (event);
    return TRUE;
  }
  return GST_BASE_TRANSFORM_CLASS (parent_class)->src_event (trans, event);
}

/* The size frames are processed at. */
static cv::Size
gst_bg_sub_work_size (cv::Size frame, double scale)
{
  return cv::Size (std::max (1, (int)std::lround (frame.width * scale)),
      std::max (1, (int)std::lround (frame.height * scale)));
}

/* Whether scale keeps enough of a frame to find people in: the reduced frame's smaller side at
 * least MIN_WORK_SIDE pixels (a frame already smaller is processed as it is). */
static bool
gst_bg_sub_scale_fits (cv::Size frame, double scale)
{
  const cv::Size work = gst_bg_sub_work_size (frame, scale);
  return std::min (work.width, work.height) >=
         std::min (MIN_WORK_SIDE, std::min (frame.width, frame.height));
}

/* The smallest scale, in hundredths, that fits frames of this size. */
static double
gst_bg_sub_min_scale (cv::Size frame)
{
  const int side = std::min (frame.width, frame.height);
  return std::min (1.0, std::ceil (100.0 * MIN_WORK_SIDE / side) / 100.0);
}

static gboolean
gst_bg_sub_set_info (GstVideoFilter *filter, GstCaps *incaps, GstVideoInfo *in_info,
    GstCaps *outcaps, GstVideoInfo *out_info)
{
  GstBgSub *self = GST_BG_SUB (filter);
  GstBgSubPrivate *p = self->priv;
  (void)incaps;
  (void)outcaps;
  (void)out_info;
  const cv::Size size (GST_VIDEO_INFO_WIDTH (in_info), GST_VIDEO_INFO_HEIGHT (in_info));
  const bool gray = GST_VIDEO_INFO_FORMAT (in_info) == GST_VIDEO_FORMAT_GRAY8;
  const double rate = GST_VIDEO_INFO_FPS_N (in_info) > 0 && GST_VIDEO_INFO_FPS_D (in_info) > 0
                          ? (double)GST_VIDEO_INFO_FPS_N (in_info) / GST_VIDEO_INFO_FPS_D (in_info)
                          : IN_PLACE_DEFAULT_FPS;
  GST_OBJECT_LOCK (self);
  if (rate != p->frame_rate)
    p->tuning_dirty = true;
  p->frame_rate = rate;
  const double scale = p->scale;
  const bool fits = gst_bg_sub_scale_fits (size, scale);
  /* Another colour format of the same frames keeps the background learned so far. */
  const bool restart = size != p->frame_size || gray != p->frame_gray;
  if (fits) {
    p->frame_size = size;
    p->frame_gray = gray;
    p->model_dirty = p->model_dirty || restart;
  }
  GST_OBJECT_UNLOCK (self);
  if (!fits) {
    const cv::Size work = gst_bg_sub_work_size (size, scale);
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
        ("bgsub scale=%g is too small for %dx%d frames.", scale, size.width, size.height),
        ("It would process them at %dx%d pixels, where a person is a few pixels tall and "
         "nothing is found; the smaller side needs at least %d pixels. Set scale=%.2f or more "
         "(or leave it at 1).",
            work.width, work.height, MIN_WORK_SIDE, gst_bg_sub_min_scale (size)));
    return FALSE;
  }
  GST_DEBUG_OBJECT (self, "new format %s %dx%d: the background model %s",
      GST_VIDEO_INFO_NAME (in_info), size.width, size.height, restart ? "restarts" : "goes on");
  return TRUE;
}

/* What a frame is processed with, copied from the properties under the object lock: the model
 * and its pool are built outside it, since building can throw and the error posted then takes
 * the same lock. */
struct BgSubSettings {
  locomotion::BackgroundParams params;
  double scale = DEFAULT_PROP_SCALE;
  bool rebuild = false;
  bool retune = false;
  bool show_mask = false;
  bool heights = false; /* heights_copy is new for the model */
};

/* Called with the object lock held; only copies. */
static void
gst_bg_sub_take_settings (GstBgSubPrivate *p, BgSubSettings &s)
{
  locomotion::BackgroundParams &params = s.params;
  params.method = p->method == GST_BG_SUB_METHOD_KNN ? locomotion::BackgroundMethod::Knn
                                                     : locomotion::BackgroundMethod::Mog2;
  params.history = p->history;
  params.var_threshold = p->var_threshold;
  params.learning_rate = p->learning_rate < 0 ? -1.0 : p->learning_rate;
  params.detect_shadows = p->detect_shadows;
  params.shadow_threshold = p->shadow_threshold;
  params.shadow_min_correlation = p->shadow_correlation;
  params.shadow_window = p->shadow_window;
  params.shadow_min_texture = p->shadow_texture;
  params.morph_size = p->morph_size;
  params.fit_cleanup = p->fit_cleanup;
  params.upright_shadow = p->upright_shadow;
  /* min-blob-area is in full-frame pixels; the model counts processed pixels. */
  params.min_blob_area = (int)std::lround (p->min_blob_area * p->scale * p->scale);
  /* in-place-time in frames: how long a place must stay active and the activity's window;
   * frames are compared with the one about 0.12 s before (InPlaceParams::lag_frames). */
  const double fps = std::min (p->frame_rate, 1000.0);
  params.in_place.min_frames =
      p->in_place_time > 0 ? std::max (1, (int)std::lround (p->in_place_time * fps)) : 0;
  params.in_place.time_constant_frames = std::max (1.0, p->in_place_time * fps);
  params.in_place.lag_frames = std::clamp ((int)std::lround (0.12 * fps), 1, 100);
  s.scale = p->scale;
  s.rebuild = p->model_dirty || !p->model;
  s.retune = p->tuning_dirty;
  s.show_mask = p->show_mask;
  s.heights = p->heights_dirty || s.rebuild;
  if (s.heights)
    p->heights_copy.assign (p->person_heights.begin (), p->person_heights.end ());
  p->heights_dirty = false;
  p->model_dirty = false;
  p->tuning_dirty = false;
  /* Held regions: copied here, scaled to processed pixels outside the lock. */
  p->hold_copy.assign (p->hold.begin (), p->hold.end ());
}

/* (Re)builds the model and the pool of mask buffers for the current frame size, in the streaming
 * thread without the object lock. A failure leaves no model, so that the next frame tries
 * again. */
static void
gst_bg_sub_rebuild (GstBgSub *self, const GstVideoInfo *info, const BgSubSettings &s)
{
  GstBgSubPrivate *p = self->priv;
  const cv::Size frame (GST_VIDEO_INFO_WIDTH (info), GST_VIDEO_INFO_HEIGHT (info));

  p->model.reset ();
  loco_buffer_pool_clear (&p->mask_pool);
  p->work_size = gst_bg_sub_work_size (frame, s.scale);
  const guint64 stride = GST_ROUND_UP_4 ((guint64)p->work_size.width);
  const guint64 bytes = stride * (guint64)p->work_size.height;
  if (bytes > G_MAXUINT)
    throw std::runtime_error ("a mask of " + std::to_string (p->work_size.width) + "x" +
                              std::to_string (p->work_size.height) +
                              " pixels does not fit a buffer; lower scale");
  p->mask_stride = (guint)stride;
  p->mask_pool = loco_buffer_pool_new (bytes, 4, "mask");
  p->model = std::make_unique<locomotion::BackgroundSubtractor> (s.params);
  GST_INFO_OBJECT (self, "processing %dx%d frames at %dx%d", frame.width, frame.height,
      p->work_size.width, p->work_size.height);
}

static GstFlowReturn
gst_bg_sub_transform_frame_ip (GstVideoFilter *filter, GstVideoFrame *frame)
{
  GstBgSub *self = GST_BG_SUB (filter);
  GstBgSubPrivate *p = self->priv;
  GstBuffer *mask_buf = NULL;
  GstMapInfo map = GST_MAP_INFO_INIT;
  bool mapped = false;

  BgSubSettings s;
  GST_OBJECT_LOCK (self);
  gst_bg_sub_take_settings (p, s);
  const cv::Size hold_size = p->hold_size;
  GST_OBJECT_UNLOCK (self);

  try {
    if (s.rebuild) {
      gst_bg_sub_rebuild (self, &frame->info, s);
    } else if (s.retune) {
      p->model->set_learning_rate (s.params.learning_rate);
      p->model->set_cleanup (s.params.morph_size, s.params.min_blob_area);
      p->model->set_in_place (s.params.in_place);
      p->model->set_person_fit (s.params.fit_cleanup, s.params.upright_shadow);
    }
    if (s.heights) {
      /* Frame rows to processed rows, heights to processed pixels (nearest row). */
      p->heights_work.clear ();
      const size_t rows = p->heights_copy.size ();
      if (rows > 0) {
        const double sy = (double)p->work_size.height / rows;
        for (int y = 0; y < p->work_size.height; y++) {
          const long r = std::clamp (std::lround ((y + 0.5) / sy - 0.5), 0L, (long)rows - 1);
          p->heights_work.push_back ((float)(p->heights_copy[r] * sy));
        }
      }
      p->model->set_person_heights (p->heights_work);
    }
    /* Held regions in processed pixels (the tracker's frames may have been scaled since). */
    p->held_work.clear ();
    if (hold_size.width > 0 && hold_size.height > 0) {
      const double hx = (double)p->work_size.width / hold_size.width;
      const double hy = (double)p->work_size.height / hold_size.height;
      for (const cv::Rect &r : p->hold_copy)
        p->held_work.emplace_back ((int)std::floor (r.x * hx), (int)std::floor (r.y * hy),
            (int)std::ceil (r.width * hx), (int)std::ceil (r.height * hy));
    }

    if (gst_buffer_pool_acquire_buffer (p->mask_pool, &mask_buf, NULL) != GST_FLOW_OK)
      return GST_FLOW_FLUSHING;

    const cv::Mat &image = p->converter.to_bgr (frame, p->work_size);
    if (!gst_buffer_map (mask_buf, &map, GST_MAP_WRITE))
      throw std::runtime_error ("could not map a mask buffer");
    mapped = true;
    /* The core writes straight into the pooled buffer. */
    cv::Mat mask (p->work_size, CV_8UC1, map.data, p->mask_stride);
    p->model->apply (image, p->held_work, mask, p->blobs, s.show_mask);
    CV_Assert (mask.data == map.data);
    if (s.show_mask)
      loco_frame_fill_gray (frame, mask, p->show_scratch);
    gst_buffer_unmap (mask_buf, &map);
    mapped = false;

    const int fw = GST_VIDEO_FRAME_WIDTH (frame), fh = GST_VIDEO_FRAME_HEIGHT (frame);
    const double sx = (double)fw / p->work_size.width, sy = (double)fh / p->work_size.height;
    p->meta_blobs.clear ();
    for (const auto &b : p->blobs)
      p->meta_blobs.push_back (loco_blob_to_meta (b, sx, sy));
    GstLocoMaskMeta *meta = gst_buffer_add_loco_mask_meta (
        frame->buffer, mask_buf, p->work_size.width, p->work_size.height, p->mask_stride, fw, fh);
    gst_loco_mask_meta_set_blobs (meta, p->meta_blobs.data (), p->meta_blobs.size ());
    gst_buffer_unref (mask_buf);
    GST_LOG_OBJECT (self, "%zu blobs", p->meta_blobs.size ());
  } catch (const std::exception &e) {
    if (mapped)
      gst_buffer_unmap (mask_buf, &map);
    if (mask_buf)
      gst_buffer_unref (mask_buf);
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Background subtraction failed: %s", e.what ()),
        ("On a %dx%d %s frame at scale %g. Check the properties and the input; if they are "
         "sound, report this with the pipeline and GST_DEBUG=bgsub:5.",
            GST_VIDEO_FRAME_WIDTH (frame), GST_VIDEO_FRAME_HEIGHT (frame),
            GST_VIDEO_INFO_NAME (&frame->info), s.scale));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}
