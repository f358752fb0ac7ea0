// SPDX-License-Identifier: LGPL-2.1-or-later
/* gst-locomotion: people on the ground plane of a calibrated camera
 * Copyright (C) 2026 gst-locomotion developers
 *
 * This library is free software; you can redistribute it and/or modify it under the terms of the
 * GNU Library General Public License as published by the Free Software Foundation; either
 * version 2 of the License, or (at your option) any later version.
 */

/**
 * SECTION:element-humantrack
 * @title: humantrack
 *
 * Tracks people on the ground plane of a calibrated camera, from the foreground mask that
 * `bgsub` attaches (#GstLocoMaskMeta). Blobs become person hypotheses gated by the height a
 * person would have at their ground position (a blob holding several people is split at head
 * candidates, fragments of one person are merged); a Kalman filter per person and a global
 * assignment per frame keep identities through short occlusions and crossings. Each frame leaves
 * with a #GstLocoTrackMeta: per track its id, status, image box, foot and head points, ground
 * position (metres), height, velocity, speed and heading.
 *
 * People who stop stay tracked: humantrack sends the boxes of its confirmed tracks upstream (a
 * custom upstream event) and `bgsub` does not learn them into the background while they are
 * there, so a person standing still for minutes stays foreground. `hold-background=false` turns
 * this off.
 *
 * A message is posted on the bus when a track is confirmed (`track-started`) and when it is
 * removed (`track-ended`), with its id, frame number and time.
 *
 * Without `camera` a default camera is used (a view from 4 m up, tilted 25° down, 56° across:
 * `examples/cameras/default.yml`) with a warning: distances and speeds are then rough. Camera
 * files calibrated for another frame size of the same aspect ratio are rescaled.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 -m filesrc location=/usr/share/doc/opencv-doc/examples/data/vtest.avi ! \
 *     decodebin ! videoconvert ! bgsub ! \
 *     humantrack camera=examples/cameras/pets09-view001.yml framerate=7/1 ! fakesink
 * ]| tracks the pedestrians of PETS 2009 view 1 (captured at 7 fps although its AVI header says
 * 10).
 */

#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gsthumantrack.h"
#include "gstlococonvert.h"
#include "gstlocoevents.h"
#include "gstlocoframe.h"
#include "gstlocogap.h"

#include <gst/locomotion/locomotion.h>
#include <gst/video/video.h>
#include <locomotion/camera.hpp>
#include <locomotion/tracker.hpp>

#include <memory>
#include <algorithm>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_human_track_debug);
#define GST_CAT_DEFAULT gst_human_track_debug

enum {
  PROP_0,
  PROP_CAMERA,
  PROP_FRAMERATE,
  PROP_MIN_HEIGHT,
  PROP_MAX_HEIGHT,
  PROP_GATE_DISTANCE,
  PROP_CONFIRM_FRAMES,
  PROP_DROP_TIME,
  PROP_DROP_FRAMES,
  PROP_HOLD_BACKGROUND,
};

#define DEFAULT_PROP_CAMERA NULL
#define DEFAULT_PROP_MIN_HEIGHT 1.5
#define DEFAULT_PROP_MAX_HEIGHT 2.0
#define DEFAULT_PROP_GATE_DISTANCE 1.5
#define DEFAULT_PROP_CONFIRM_FRAMES 5
#define DEFAULT_PROP_DROP_TIME 3.0
#define DEFAULT_PROP_DROP_FRAMES 0
#define DEFAULT_PROP_HOLD_BACKGROUND TRUE

/* Fastest capture rate accepted: above it people move under a pixel between frames and times
 * round away (2147483647/1 froze the gait phases downstream). */
#define MAX_CAPTURE_FPS 1000

struct GstHumanTrackPrivate {
  /* Properties (under the object lock). */
  std::string camera_path;
  gint fps_n = 0, fps_d = 1;
  double min_height = DEFAULT_PROP_MIN_HEIGHT;
  double max_height = DEFAULT_PROP_MAX_HEIGHT;
  double gate_distance = DEFAULT_PROP_GATE_DISTANCE;
  int confirm_frames = DEFAULT_PROP_CONFIRM_FRAMES;
  double drop_time = DEFAULT_PROP_DROP_TIME;
  int drop_frames = DEFAULT_PROP_DROP_FRAMES;
  bool hold_background = DEFAULT_PROP_HOLD_BACKGROUND;
  bool tracker_dirty = true;
  /* The min-height/max-height pair last warned about, so that it is said once. */
  double warned_min = -1, warned_max = -1;

  /* Streaming state. */
  std::unique_ptr<locomotion::Camera> calibrated; /* as loaded, any size */
  std::unique_ptr<locomotion::Camera> camera;     /* for the negotiated frame size */
  std::unique_ptr<locomotion::PersonTracker> tracker;
  GstVideoInfo info;
  guint64 frame = 0;
  /* After a flushing seek the next frame is numbered by its stream position. */
  bool renumber = false;
  double last_t = -1;
  /* The last buffer's timestamp, to count the frames missing before the next one. */
  GstClockTime last_pts = GST_CLOCK_TIME_NONE;
  bool warned_no_mask = false;
  bool sent_empty_hold = true;
  bool camera_event_due = true; /* the camera event goes out before the next buffer */
  /* Scratch of the person-heights event sent upstream (see loco_person_heights_event_new). */
  std::vector<double> person_heights;
  std::vector<locomotion::Blob> blobs;
  /* The frame's colours at the mask meta's frame size, for the tracker's appearance term. */
  LocoFrameConverter colours;
  std::vector<GstLocoTrack> meta_tracks;
  std::vector<cv::Rect> hold;
  /* Confirmed tracks of the last frame and of this one, to tell which ended and where; a few
   * tracks, so searched linearly, and reused between frames. */
  std::vector<locomotion::Track> confirmed, confirmed_now;
};

struct _GstHumanTrack {
  GstBaseTransform parent;
  GstHumanTrackPrivate *priv;
};

#define gst_human_track_parent_class parent_class
G_DEFINE_TYPE (GstHumanTrack, gst_human_track, GST_TYPE_BASE_TRANSFORM);
GST_ELEMENT_REGISTER_DEFINE (humantrack, "humantrack", GST_RANK_NONE, GST_TYPE_HUMAN_TRACK);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE (
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE (
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

static void gst_human_track_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec);
static void gst_human_track_get_property (
    GObject *object, guint prop_id, GValue *value, GParamSpec *pspec);
static void gst_human_track_finalize (GObject *object);
static gboolean gst_human_track_start (GstBaseTransform *trans);
static gboolean gst_human_track_stop (GstBaseTransform *trans);
static gboolean gst_human_track_set_caps (
    GstBaseTransform *trans, GstCaps *incaps, GstCaps *outcaps);
static gboolean gst_human_track_sink_event (GstBaseTransform *trans, GstEvent *event);
static GstFlowReturn gst_human_track_transform_ip (GstBaseTransform *trans, GstBuffer *buf);

static void
gst_human_track_class_init (GstHumanTrackClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  const GParamFlags flags = (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const GParamFlags live = (GParamFlags)(flags | GST_PARAM_MUTABLE_PLAYING);

  gobject_class->set_property = gst_human_track_set_property;
  gobject_class->get_property = gst_human_track_get_property;
  gobject_class->finalize = gst_human_track_finalize;

  /**
   * GstHumanTrack:camera:
   *
   * The camera's calibration file.
   */
  g_object_class_install_property (gobject_class, PROP_CAMERA,
      g_param_spec_string ("camera", "Camera file",
          "Camera calibration: an OpenCV FileStorage YAML/JSON file (full form: camera_matrix, "
          "distortion_coefficients, rvec, tvec; or simple form: focal_length_px, "
          "camera_height_m, tilt_deg) or a Tsai calibration XML (PETS); unset: a default camera "
          "4 m up, tilted 25 degrees down",
          DEFAULT_PROP_CAMERA, (GParamFlags)(flags | GST_PARAM_MUTABLE_READY)));
  /**
   * GstHumanTrack:framerate:
   *
   * The true frame rate, where the container's is wrong.
   */
  g_object_class_install_property (gobject_class, PROP_FRAMERATE,
      gst_param_spec_fraction ("framerate", "Frame rate",
          "The rate at which the frames were captured, for speeds in m/s, where the container "
          "says otherwise (vtest.avi: 7/1 although its header says 10/1); 0/1 uses the "
          "timestamps; at most 1000/1 (a faster rate fails at start)",
          0, 1, G_MAXINT, 1, 0, 1, (GParamFlags)(flags | GST_PARAM_MUTABLE_READY)));
  /**
   * GstHumanTrack:min-height:
   *
   * Shortest person accepted.
   */
  g_object_class_install_property (gobject_class, PROP_MIN_HEIGHT,
      g_param_spec_double ("min-height", "Minimum height",
          "Shortest standing height in metres a blob may show to be taken for a person (a "
          "tolerance of 0.1 m, or of 3 pixels at the person where that is more, as for a "
          "far person, is added for ragged masks); at most max-height (else an error "
          "at start, a warning in PLAYING, where the previous heights stay in use); restarts "
          "tracking",
          0.3, 3.0, DEFAULT_PROP_MIN_HEIGHT, live));
  /**
   * GstHumanTrack:max-height:
   *
   * Tallest person accepted.
   */
  g_object_class_install_property (gobject_class, PROP_MAX_HEIGHT,
      g_param_spec_double ("max-height", "Maximum height",
          "Tallest standing height in metres a blob may show to be taken for a person; at least "
          "min-height; restarts tracking",
          0.3, 3.0, DEFAULT_PROP_MAX_HEIGHT, live));
  /**
   * GstHumanTrack:gate-distance:
   *
   * How far a detection may be from a track's prediction.
   */
  g_object_class_install_property (gobject_class, PROP_GATE_DISTANCE,
      g_param_spec_double ("gate-distance", "Gate distance",
          "Largest distance in metres on the ground between a track's predicted position and a "
          "detection it takes (also gated at 99 % of the filter's uncertainty); restarts "
          "tracking",
          0.1, 10.0, DEFAULT_PROP_GATE_DISTANCE, live));
  /**
   * GstHumanTrack:confirm-frames:
   *
   * Frames a new track must be seen before it is a person.
   */
  g_object_class_install_property (gobject_class, PROP_CONFIRM_FRAMES,
      g_param_spec_int ("confirm-frames", "Frames to confirm",
          "Frames a new track must be detected in before it is confirmed as a person (tentative "
          "before; a tentative track missed 2 frames in a row is dropped); restarts tracking",
          1, 1000, DEFAULT_PROP_CONFIRM_FRAMES, live));
  /**
   * GstHumanTrack:drop-time:
   *
   * Seconds a lost track is kept, in capture time (see framerate), so that a hidden person is
   * waited for as long at 7 fps as at 50.
   */
  g_object_class_install_property (gobject_class, PROP_DROP_TIME,
      g_param_spec_double ("drop-time", "Time to drop",
          "Seconds of capture time a confirmed track may go undetected (lost: its position "
          "predicted, not reported as seen) before it is removed; restarts tracking",
          0.01, 3600.0, DEFAULT_PROP_DROP_TIME, live));
  /**
   * GstHumanTrack:drop-frames:
   *
   * A limit in frames on how long a lost track is kept, besides drop-time.
   */
  g_object_class_install_property (gobject_class, PROP_DROP_FRAMES,
      g_param_spec_int ("drop-frames", "Frames to drop",
          "Also remove a lost track after this many consecutive undetected frames, whichever "
          "of this and drop-time comes first; 0: no limit in frames; restarts tracking",
          0, 100000, DEFAULT_PROP_DROP_FRAMES, live));
  /**
   * GstHumanTrack:hold-background:
   *
   * Keeps tracked people out of bgsub's background.
   */
  g_object_class_install_property (gobject_class, PROP_HOLD_BACKGROUND,
      g_param_spec_boolean ("hold-background", "Hold background",
          "Ask bgsub upstream not to learn the confirmed people into its background, so that "
          "people who stand still stay foreground and tracked",
          DEFAULT_PROP_HOLD_BACKGROUND, live));

  gst_element_class_set_static_metadata (element_class, "Human tracker", "Analyzer/Video",
      "Tracks people on the ground plane of a calibrated camera from a foreground mask meta and "
      "attaches their tracks as a meta",
      "gst-locomotion developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_human_track_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_human_track_stop);
  trans_class->set_caps = GST_DEBUG_FUNCPTR (gst_human_track_set_caps);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_human_track_sink_event);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_human_track_transform_ip);
  /* In place, never passthrough: the meta is added to the buffer. */
  trans_class->passthrough_on_same_caps = FALSE;
  trans_class->transform_ip_on_passthrough = FALSE;

  GST_DEBUG_CATEGORY_INIT (gst_human_track_debug, "humantrack", 0, "Human tracker");
}

static void
gst_human_track_init (GstHumanTrack *self)
{
  self->priv = new GstHumanTrackPrivate ();
  gst_video_info_init (&self->priv->info);
  gst_base_transform_set_in_place (GST_BASE_TRANSFORM (self), TRUE);
}

static void
gst_human_track_finalize (GObject *object)
{
  GstHumanTrack *self = GST_HUMAN_TRACK (object);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
gst_human_track_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec)
{
  GstHumanTrack *self = GST_HUMAN_TRACK (object);
  GstHumanTrackPrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_CAMERA: {
      const gchar *path = g_value_get_string (value);
      p->camera_path = path ? path : "";
      break;
    }
    case PROP_FRAMERATE:
      p->fps_n = gst_value_get_fraction_numerator (value);
      p->fps_d = gst_value_get_fraction_denominator (value);
      p->camera_event_due = true;
      break;
    case PROP_MIN_HEIGHT:
      p->min_height = g_value_get_double (value);
      break;
    case PROP_MAX_HEIGHT:
      p->max_height = g_value_get_double (value);
      break;
    case PROP_GATE_DISTANCE:
      p->gate_distance = g_value_get_double (value);
      break;
    case PROP_CONFIRM_FRAMES:
      p->confirm_frames = g_value_get_int (value);
      break;
    case PROP_DROP_TIME:
      p->drop_time = g_value_get_double (value);
      break;
    case PROP_DROP_FRAMES:
      p->drop_frames = g_value_get_int (value);
      break;
    case PROP_HOLD_BACKGROUND:
      p->hold_background = g_value_get_boolean (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  if (prop_id != PROP_HOLD_BACKGROUND)
    p->tracker_dirty = true;
  GST_OBJECT_UNLOCK (self);
}

static void
gst_human_track_get_property (GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstHumanTrack *self = GST_HUMAN_TRACK (object);
  GstHumanTrackPrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_CAMERA:
      g_value_set_string (value, p->camera_path.empty () ? NULL : p->camera_path.c_str ());
      break;
    case PROP_FRAMERATE:
      gst_value_set_fraction (value, p->fps_n, p->fps_d);
      break;
    case PROP_MIN_HEIGHT:
      g_value_set_double (value, p->min_height);
      break;
    case PROP_MAX_HEIGHT:
      g_value_set_double (value, p->max_height);
      break;
    case PROP_GATE_DISTANCE:
      g_value_set_double (value, p->gate_distance);
      break;
    case PROP_CONFIRM_FRAMES:
      g_value_set_int (value, p->confirm_frames);
      break;
    case PROP_DROP_TIME:
      g_value_set_double (value, p->drop_time);
      break;
    case PROP_DROP_FRAMES:
      g_value_set_int (value, p->drop_frames);
      break;
    case PROP_HOLD_BACKGROUND:
      g_value_set_boolean (value, p->hold_background);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* Reads the camera file at start, so that a bad file fails the pipeline before any frame. */
static gboolean
gst_human_track_start (GstBaseTransform *trans)
{
  GstHumanTrack *self = GST_HUMAN_TRACK (trans);
  GstHumanTrackPrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  const std::string path = p->camera_path;
  const gint fps_n = p->fps_n, fps_d = p->fps_d;
  const double min_height = p->min_height, max_height = p->max_height;
  GST_OBJECT_UNLOCK (self);
  if (fps_n > 0 && gst_util_fraction_compare (fps_n, fps_d, MAX_CAPTURE_FPS, 1) > 0) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
        ("humantrack framerate=%d/%d is not a capture rate.", fps_n, fps_d),
        ("Give the rate the camera captured at, at most %d/1 (vtest.avi: 7/1), or 0/1 to use "
         "the timestamps.",
            MAX_CAPTURE_FPS));
    return FALSE;
  }
  if (min_height > max_height) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
        ("humantrack min-height (%.2f m) is above max-height (%.2f m).", min_height, max_height),
        ("Nobody can be both: no blob would be taken for a person. Set min-height at most "
         "max-height (defaults 1.5 and 2.0 m)."));
    return FALSE;
  }
  p->calibrated.reset ();
  if (path.empty ()) {
    GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS, ("humantrack has no camera file."),
        ("Set camera=FILE (see examples/cameras/); using a default camera 4 m up, tilted 25 "
         "degrees down, 56 degrees across: ground positions, heights and speeds are rough."));
    return TRUE;
  }
  try {
    p->calibrated = std::make_unique<locomotion::Camera> (locomotion::Camera::load (path));
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ, ("Cannot use camera file \"%s\".", path.c_str ()),
        ("%s", e.what ()));
    return FALSE;
  }
  return TRUE;
}

static gboolean
gst_human_track_stop (GstBaseTransform *trans)
{
  GstHumanTrackPrivate *p = GST_HUMAN_TRACK (trans)->priv;
  p->tracker.reset ();
  p->camera.reset ();
  p->frame = 0;
  p->last_pts = GST_CLOCK_TIME_NONE;
  p->renumber = false;
  p->last_t = -1;
  p->warned_no_mask = false;
  p->confirmed.clear ();
  return TRUE;
}

static gboolean
gst_human_track_set_caps (GstBaseTransform *trans, GstCaps *incaps, GstCaps *outcaps)
{
  GstHumanTrack *self = GST_HUMAN_TRACK (trans);
  GstHumanTrackPrivate *p = self->priv;
  (void)outcaps;

  GstVideoInfo info;
  if (!gst_video_info_from_caps (&info, incaps)) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("humantrack cannot read the video caps."),
        ("caps: %" GST_PTR_FORMAT, incaps));
    return FALSE;
  }
  /* Another format or rate of frames of the same size: the same camera, tracking goes on. */
  const bool same_size = p->camera &&
                         GST_VIDEO_INFO_WIDTH (&info) == GST_VIDEO_INFO_WIDTH (&p->info) &&
                         GST_VIDEO_INFO_HEIGHT (&info) == GST_VIDEO_INFO_HEIGHT (&p->info);
  p->info = info;
  if (same_size)
    return TRUE;
  const cv::Size size (GST_VIDEO_INFO_WIDTH (&p->info), GST_VIDEO_INFO_HEIGHT (&p->info));
  try {
    if (p->calibrated)
      p->camera = std::make_unique<locomotion::Camera> (p->calibrated->resized (size));
    else
      p->camera = std::make_unique<locomotion::Camera> (locomotion::Camera::from_simple (
          { size.width, size.height, 600.0 * size.width / 640.0, 4.0, 25.0, 0.0, 0.0 }));
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (
        self, RESOURCE, SETTINGS, ("The camera does not fit the video."), ("%s", e.what ()));
    return FALSE;
  }
  GST_OBJECT_LOCK (self);
  p->tracker_dirty = true;
  p->camera_event_due = true;
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static gboolean
gst_human_track_sink_event (GstBaseTransform *trans, GstEvent *event)
{
  GstHumanTrackPrivate *p = GST_HUMAN_TRACK (trans)->priv;
  /* After a flushing seek nobody is where they were. */
  if (GST_EVENT_TYPE (event) == GST_EVENT_FLUSH_STOP) {
    if (p->tracker)
      p->tracker->reset ();
    p->last_t = -1;
    p->last_pts = GST_CLOCK_TIME_NONE;
    p->confirmed.clear ();
    p->renumber = true;
  }
  /* Timestamps of another segment are not comparable: no gap is read across it. */
  if (GST_EVENT_TYPE (event) == GST_EVENT_SEGMENT)
    p->last_pts = GST_CLOCK_TIME_NONE;
  return GST_BASE_TRANSFORM_CLASS (parent_class)->sink_event (trans, event);
}

static void
gst_human_track_post (GstHumanTrack *self, const char *name, const locomotion::Track &t,
    guint64 frame, GstClockTime pts)
{
  GstStructure *s = gst_structure_new (name, "id", G_TYPE_UINT, (guint)t.id, "frame", G_TYPE_UINT64,
      frame, "timestamp", G_TYPE_UINT64, pts, "ground-x", G_TYPE_DOUBLE, t.ground.x (), "ground-y",
      G_TYPE_DOUBLE, t.ground.y (), "height", G_TYPE_DOUBLE, t.height_m, NULL);
  gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));
}

/* Frame time in seconds: from the stated frame rate, else the timestamps, else the caps rate. */
static bool
gst_human_track_time (GstHumanTrack *self, GstBuffer *buf, gint fps_n, gint fps_d, double &t)
{
  GstHumanTrackPrivate *p = self->priv;
  if (fps_n > 0)
    t = (double)p->frame * fps_d / fps_n;
  else if (GST_BUFFER_PTS_IS_VALID (buf))
    t = (double)GST_BUFFER_PTS (buf) / GST_SECOND;
  else if (GST_VIDEO_INFO_FPS_N (&p->info) > 0)
    t = (double)p->frame * GST_VIDEO_INFO_FPS_D (&p->info) / GST_VIDEO_INFO_FPS_N (&p->info);
  else
    return false;
  /* Repeated timestamps would stall the filter: keep time moving. */
  if (p->last_t >= 0 && t <= p->last_t)
    t = p->last_t + 1e-3;
  p->last_t = t;
  return true;
}

/* The frame number of a buffer's stream position at the stream's rate (a seek to 16 s of a
 * 10 fps file is frame 160); false where the pts or the rate is unknown. */
static bool
gst_human_track_position_frame (GstHumanTrack *self, GstBuffer *buf, guint64 &frame)
{
  GstHumanTrackPrivate *p = self->priv;
  const GstSegment *segment = &GST_BASE_TRANSFORM (self)->segment;
  if (!GST_BUFFER_PTS_IS_VALID (buf) || segment->format != GST_FORMAT_TIME ||
      GST_VIDEO_INFO_FPS_N (&p->info) <= 0)
    return false;
  const guint64 position =
      gst_segment_to_stream_time (segment, GST_FORMAT_TIME, GST_BUFFER_PTS (buf));
  if (!GST_CLOCK_TIME_IS_VALID (position))
    return false;
  frame = gst_util_uint64_scale_round (position, GST_VIDEO_INFO_FPS_N (&p->info),
      (guint64)GST_VIDEO_INFO_FPS_D (&p->info) * GST_SECOND);
  return true;
}

static GstFlowReturn
gst_human_track_transform_ip (GstBaseTransform *trans, GstBuffer *buf)
{
  GstHumanTrack *self = GST_HUMAN_TRACK (trans);
  GstHumanTrackPrivate *p = self->priv;

  if (p->renumber) {
    guint64 frame;
    if (gst_human_track_position_frame (self, buf, frame)) {
      GST_DEBUG_OBJECT (self, "after the seek, frame %" G_GUINT64_FORMAT, frame);
      p->frame = frame;
    }
    p->renumber = false;
  }
  /* Frames that never came (a live source fell behind, or an element upstream answered QoS):
   * the frame number, and the capture time counted from it at a stated framerate, skip them. */
  p->frame += (guint64)loco_frames_missing (p->last_pts, GST_BUFFER_PTS (buf), &p->info);
  p->last_pts = GST_BUFFER_PTS (buf);

  GstLocoMaskMeta *mask_meta = gst_buffer_get_loco_mask_meta (buf);
  if (!mask_meta) {
    if (!p->warned_no_mask) {
      GST_ELEMENT_WARNING (self, STREAM, FAILED, ("humantrack got frames without a mask."),
          ("No GstLocoMaskMeta on the buffer: put bgsub before humantrack. Frames pass on "
           "untracked."));
      p->warned_no_mask = true;
    }
    p->frame++;
    return GST_FLOW_OK;
  }

  try {
    /* Settings are copied under the lock; the tracker is built outside it. */
    GST_OBJECT_LOCK (self);
    const bool rebuild = p->tracker_dirty || !p->tracker;
    p->tracker_dirty = false;
    locomotion::TrackerParams params;
    params.detection.min_height_m = p->min_height;
    params.detection.max_height_m = p->max_height;
    params.gate_max_m = p->gate_distance;
    params.confirm_frames = p->confirm_frames;
    params.drop_seconds = p->drop_time;
    params.drop_frames = p->drop_frames;
    const gint fps_n = p->fps_n, fps_d = p->fps_d;
    const bool hold = p->hold_background;
    const bool send_camera = p->camera_event_due;
    p->camera_event_due = false;
    GST_OBJECT_UNLOCK (self);

    const double min_h = params.detection.min_height_m, max_h = params.detection.max_height_m;
    if (rebuild && min_h > max_h && p->tracker) {
      /* Changed in PLAYING (perhaps one of the two on its way to a new pair): say so once and
       * keep tracking with the heights in use. */
      if (min_h != p->warned_min || max_h != p->warned_max)
        GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
            ("humantrack min-height (%.2f m) is above max-height (%.2f m).", min_h, max_h),
            ("Nobody can be both; the previous heights (%.2f to %.2f m) stay in use until "
             "min-height is at most max-height.",
                p->tracker->params ().detection.min_height_m,
                p->tracker->params ().detection.max_height_m));
      p->warned_min = min_h;
      p->warned_max = max_h;
    } else if (rebuild) {
      if (min_h > max_h) {
        GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
            ("humantrack min-height (%.2f m) is above max-height (%.2f m).", min_h, max_h),
            ("Nobody can be both: set min-height at most max-height."));
        return GST_FLOW_ERROR;
      }
      p->tracker = std::make_unique<locomotion::PersonTracker> (*p->camera, params);
      p->last_t = -1;
      p->confirmed.clear ();
      p->warned_min = p->warned_max = -1;
    }

    /* The elements after us (locomotiondecode) project with the same camera and frame rate. */
    if (send_camera)
      gst_pad_push_event (GST_BASE_TRANSFORM_SRC_PAD (trans),
          loco_camera_event_new (*p->camera, fps_n, fps_n > 0 ? fps_d : 1));

    /* bgsub before us fits its mask clean-up to the size of the shortest person we accept. */
    if ((rebuild || send_camera) && p->tracker) {
      locomotion::person_image_heights (
          p->tracker->camera (), p->tracker->params ().detection.min_height_m, p->person_heights);
      gst_pad_push_event (
          GST_BASE_TRANSFORM_SINK_PAD (trans), loco_person_heights_event_new (p->person_heights));
    }

    double t;
    if (!gst_human_track_time (self, buf, fps_n, fps_d, t)) {
      GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("humantrack cannot tell the time of frames."),
          ("Buffers have no timestamps and the caps no frame rate: set framerate=N/D."));
      return GST_FLOW_ERROR;
    }

    p->blobs.clear ();
    for (guint i = 0; i < mask_meta->n_blobs; i++)
      p->blobs.push_back (loco_blob_from_meta (mask_meta->blobs[i]));
    GstMapInfo map;
    if (!gst_buffer_map (mask_meta->mask, &map, GST_MAP_READ))
      throw std::runtime_error ("cannot map the foreground mask");
    const cv::Mat mask (
        mask_meta->mask_height, mask_meta->mask_width, CV_8UC1, map.data, mask_meta->mask_stride);
    /* The meta's scale is mask pixels per frame pixel (0.5 at bgsub scale=0.5); the tracker
     * takes how many frame pixels one mask pixel spans. */
    gdouble mask_per_frame = 1.0;
    gst_loco_mask_meta_get_scale (mask_meta, &mask_per_frame, NULL);
    /* Colour tells apart people side by side. Packed RGB frames of the mask's frame size are
     * read in place (their channel order is the same for every person, which is all the
     * comparison needs); other formats are converted; gray frames have no colours. */
    GstVideoFrame vframe;
    const bool mapped = GST_VIDEO_INFO_N_COMPONENTS (&p->info) >= 3 &&
                        gst_video_frame_map (&vframe, &p->info, buf, GST_MAP_READ);
    cv::Mat colour;
    try {
      if (mapped) {
        const cv::Size size (mask_meta->frame_width, mask_meta->frame_height);
        if (GST_VIDEO_INFO_IS_RGB (&p->info) && GST_VIDEO_INFO_N_PLANES (&p->info) == 1 &&
            GST_VIDEO_INFO_WIDTH (&p->info) == size.width &&
            GST_VIDEO_INFO_HEIGHT (&p->info) == size.height)
          colour = loco_frame_plane (&vframe, 0);
        else
          colour = p->colours.to_bgr (&vframe, size);
      }
      p->tracker->update (mask, 1.0 / mask_per_frame, p->blobs, t, colour);
    } catch (...) {
      if (mapped)
        gst_video_frame_unmap (&vframe);
      gst_buffer_unmap (mask_meta->mask, &map);
      throw;
    }
    if (mapped)
      gst_video_frame_unmap (&vframe);
    gst_buffer_unmap (mask_meta->mask, &map);

    /* Track metas are in this buffer's pixels (the mask meta's frame size). */
    const double sx = (double)mask_meta->frame_width / GST_VIDEO_INFO_WIDTH (&p->info);
    const double sy = (double)mask_meta->frame_height / GST_VIDEO_INFO_HEIGHT (&p->info);
    p->meta_tracks.clear ();
    auto has = [] (const std::vector<locomotion::Track> &v, int id) {
      return std::any_of (
          v.begin (), v.end (), [id] (const locomotion::Track &k) { return k.id == id; });
    };
    std::vector<locomotion::Track> &now = p->confirmed_now;
    now.clear ();
    for (const locomotion::Track &t : p->tracker->tracks ()) {
      p->meta_tracks.push_back (loco_track_to_meta (t, sx, sy));
      if (t.status != locomotion::TrackStatus::Tentative) {
        now.push_back (t);
        if (!has (p->confirmed, t.id))
          gst_human_track_post (self, "track-started", t, p->frame, GST_BUFFER_PTS (buf));
      }
    }
    for (const locomotion::Track &last : p->confirmed)
      if (!has (now, last.id))
        gst_human_track_post (self, "track-ended", last, p->frame, GST_BUFFER_PTS (buf));
    p->confirmed.swap (now);
    gst_buffer_add_loco_track_meta (buf, p->meta_tracks.data (), p->meta_tracks.size ());

    if (hold) {
      p->tracker->hold_regions (p->hold);
      /* An empty list is sent once, to release what was held. */
      if (!p->hold.empty () || !p->sent_empty_hold) {
        gst_pad_push_event (GST_BASE_TRANSFORM_SINK_PAD (trans),
            loco_hold_regions_event_new (
                p->hold, GST_VIDEO_INFO_WIDTH (&p->info), GST_VIDEO_INFO_HEIGHT (&p->info)));
        p->sent_empty_hold = p->hold.empty ();
      }
    }
    GST_LOG_OBJECT (
        self, "frame %" G_GUINT64_FORMAT ": %zu tracks", p->frame, p->meta_tracks.size ());
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Tracking failed: %s", e.what ()),
        ("At frame %" G_GUINT64_FORMAT " of %dx%d. Check the camera file and that bgsub comes "
         "right before humantrack; if both are sound, report this with the pipeline and "
         "GST_DEBUG=humantrack:5.",
            p->frame, GST_VIDEO_INFO_WIDTH (&p->info), GST_VIDEO_INFO_HEIGHT (&p->info)));
    return GST_FLOW_ERROR;
  }
  p->frame++;
  return GST_FLOW_OK;
}
