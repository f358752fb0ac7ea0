/* gst-locomotion: walk, run or stand, gait phase and 3D pose of each tracked person
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */

/**
 * SECTION:element-locomotiondecode
 * @title: locomotiondecode
 *
 * Tracking as recognition (Zhao & Nevatia 2002): for every person that `humantrack` follows
 * (#GstLocoTrackMeta), the 32 walking and running motion templates of a motion-capture model are
 * rendered at the person's ground position, height and heading, compared with the optical flow
 * that `motionflow` measured on the person's legs (#GstLocoFlowMeta), and decoded by Viterbi in a
 * hierarchical state machine of walk, run and stand with 16 gait phases each. Each frame leaves
 * with a #GstLocoStateMeta: per track the mode, phase, state (0-15 walk, 16-31 run, 32 stand),
 * the state's posterior as confidence, and the decoded pose as 3D joints (metres) and their
 * projection (pixels).
 *
 * A frame waits for `latency` later frames before it leaves, so that its decision sees what
 * follows (fixed-lag Viterbi); the element adds that delay to the latency query. `latency=0`
 * gives the filtered estimate with no delay. At EOS the held frames leave with their decisions; a
 * flushing seek drops them and restarts every track.
 *
 * Frames are numbered by their timestamps at the caps' frame rate: where some never came (a
 * live source that fell behind, or a decoder, videoconvert or bgsub upstream that answered QoS
 * by dropping late frames), those that come keep their numbers in the video, and the decoder
 * goes through the missing ones, each track carrying on at its velocity, so that its mode
 * holds and its phase moves on through the gap. Nothing is output for a missing frame. After a
 * gap of more than a minute the decoder starts afresh.
 *
 * The camera and the true frame rate come from `humantrack` (a sticky event), so usually nothing
 * needs setting; `camera` and `framerate` override them when the tracks come from elsewhere.
 *
 * Results can also be written as JSON Lines (`json-location`, a line per frame as frames leave;
 * `offline-json-location`, whole-sequence decoding at EOS, optionally with the linear phase fit
 * of the paper's Sec. 2.4: `smooth-phase`), and as one BVH file per track (`bvh-location`).
 * Each JSON line is written whole and flushed as its frame leaves, so a pipeline that is killed
 * leaves a valid file up to its last frame out; the whole-sequence outputs are written under a
 * temporary name beside their own (`NAME.partial-…`) and renamed at EOS, so they are either
 * complete or absent (a stream stopped before EOS writes none). A
 * `locomotion-mode-changed` message is posted on the bus when a track's mode changes (and when
 * its first decision leaves).
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 -m filesrc location=scene/video.avi ! decodebin ! videoconvert ! bgsub ! \
 *     humantrack camera=scene/camera.yml ! motionflow ! \
 *     locomotiondecode json-location=out.jsonl bvh-location=track-%u.bvh ! fakesink
 * ]| prints a message whenever someone starts or stops walking or running, writes every
 * frame's decisions to out.jsonl and each person's motion to track-ID.bvh. `scene/` is a
 * generated scene with its camera (`locomotion-scene render tests/scenes/walk_small.json -o
 * scene`); for vtest.avi, `humantrack camera=examples/cameras/pets09-view001.yml framerate=7/1`.
 */

#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstlocomotiondecode.h"
#include "gstlococonvert.h"
#include "gstlocoevents.h"
#include "gstlocogap.h"

#include <gst/locomotion/locomotion.h>
#include <glib/gstdio.h>
#include <gst/video/video.h>
#include <locomotion/bvh_writer.hpp>
#include <locomotion/decoded_json.hpp>
#include <locomotion/decoder.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC (gst_locomotion_decode_debug);
#define GST_CAT_DEFAULT gst_locomotion_decode_debug

enum {
  PROP_0,
  PROP_MODEL,
  PROP_CAMERA,
  PROP_FRAMERATE,
  PROP_LATENCY,
  PROP_SIGMA,
  PROP_SPEED_PRIOR,
  PROP_SPEED_WINDOW,
  PROP_SPEED_WEIGHT,
  PROP_STAND_TEMPLATE,
  PROP_JSON_LOCATION,
  PROP_OFFLINE_JSON_LOCATION,
  PROP_SMOOTH_PHASE,
  PROP_BVH_LOCATION,
  PROP_SILHOUETTE_WEIGHT,
  PROP_HEADING_SEARCH,
  PROP_HEADING_SEARCH_TIME,
};

#define DEFAULT_PROP_LATENCY 12
#define DEFAULT_PROP_SIGMA 0.3
#define DEFAULT_PROP_SPEED_PRIOR TRUE
#define DEFAULT_PROP_SPEED_WINDOW 0.6
#define DEFAULT_PROP_SPEED_WEIGHT 0.1
#define DEFAULT_PROP_STAND_TEMPLATE TRUE
#define DEFAULT_PROP_SMOOTH_PHASE FALSE
#define DEFAULT_PROP_SILHOUETTE_WEIGHT 0.0
#define DEFAULT_PROP_HEADING_SEARCH 20.0
#define DEFAULT_PROP_HEADING_SEARCH_TIME 0.1

/* Held frames are whole video frames (1.3 MB each on vtest.avi, 3 to 8 MB at 1080p): at most
 * this many seconds of the capture rate are held (never fewer than the default latency), which
 * is several gait cycles, all a fixed-lag decision gains from. */
#define MAX_LATENCY_SECONDS 3.0
/* Fastest capture rate accepted: above it the legs move under a pixel between frames and the
 * gait phases stop advancing. */
#define MAX_CAPTURE_FPS 1000

/* Where the default model is looked for: installed; and in the source tree, but only by the
 * plugin of the build tree (an installed or packaged plugin must not read the build machine's
 * sources). */
static const char *const installed_model = LOCOMOTION_DATADIR "/locomotion-model.json";
static const char *const source_model = LOCOMOTION_SOURCE_DATADIR "/locomotion-model.json";

/* Whether this element's plugin is the one built in the build tree's gst/ folder. */
static bool
gst_locomotion_decode_from_build_tree (GstLocomotionDecode *self)
{
  GstElementFactory *factory = gst_element_get_factory (GST_ELEMENT (self));
  GstPlugin *plugin = factory ? gst_plugin_feature_get_plugin (GST_PLUGIN_FEATURE (factory)) : NULL;
  if (!plugin)
    return false;
  const gchar *file = gst_plugin_get_filename (plugin);
  bool built = false;
  if (file) {
    gchar *dir = g_path_get_dirname (file);
    gchar *here = g_canonicalize_filename (dir, NULL);
    gchar *build = g_canonicalize_filename (LOCOMOTION_BUILD_PLUGINDIR, NULL);
    built = g_strcmp0 (here, build) == 0;
    g_free (build);
    g_free (here);
    g_free (dir);
  }
  gst_object_unref (plugin);
  return built;
}

struct GstLocomotionDecodePrivate {
  /* Properties (under the object lock). */
  std::string model_path, camera_path, json_path, offline_path, bvh_path;
  gint fps_n = 0, fps_d = 1;
  guint latency = DEFAULT_PROP_LATENCY;
  double sigma = DEFAULT_PROP_SIGMA;
  bool speed_prior = DEFAULT_PROP_SPEED_PRIOR;
  double speed_window = DEFAULT_PROP_SPEED_WINDOW;
  double speed_weight = DEFAULT_PROP_SPEED_WEIGHT;
  bool stand_template = DEFAULT_PROP_STAND_TEMPLATE;
  bool smooth_phase = DEFAULT_PROP_SMOOTH_PHASE;
  double silhouette_weight = DEFAULT_PROP_SILHOUETTE_WEIGHT;
  double heading_search = DEFAULT_PROP_HEADING_SEARCH;
  double heading_search_time = DEFAULT_PROP_HEADING_SEARCH_TIME;

  /* Set up at start. */
  std::unique_ptr<locomotion::LocomotionModel> model;
  std::unique_ptr<locomotion::Camera> own_camera; /* from the camera property, as loaded */
  std::ofstream json, offline;
  std::string json_file, offline_file; /* their names, for errors */
  /* What offline is written to until EOS renames it to offline_file ("" when closed). */
  std::string offline_tmp;

  /* Streaming state. */
  std::unique_ptr<locomotion::Camera> upstream_camera; /* from humantrack's event */
  gint upstream_fps_n = 0, upstream_fps_d = 1;
  GstVideoInfo info;
  bool have_info = false;
  std::unique_ptr<locomotion::Camera> camera; /* for the negotiated frame size */
  std::unique_ptr<locomotion::LocomotionDecoder> decoder;
  double fps = 0;
  GstCaps *caps = nullptr;
  /* The held frames' duration at the stream's rate, for the latency query (object lock). */
  GstClockTime latency_time = 0;
  /* Buffers waiting for their decision, and the serialized events between them, in order. */
  std::deque<GstMiniObject *> held;
  gint64 frame = 0;
  /* The current segment, and whether the next frame is numbered by its stream position (after
   * a flushing seek), so that frame numbers stay those of the video. */
  GstSegment segment;
  bool renumber = false;
  std::vector<gint64> pts_of_frame; /* for the offline output: -1 where none, -2 missing */
  /* Frames missing from the stream (see gst_locomotion_decode_fill_gap): decoded so that the
   * phase moves on through them, never released. The last real frame's timestamp and tracks. */
  std::deque<gint64> missing_frames;
  GstClockTime last_pts = GST_CLOCK_TIME_NONE;
  std::vector<locomotion::TrackObservation> last_observations;
  gint64 first_frame = 0;
  std::map<int, locomotion::Mode> last_mode;
  bool warned_no_tracks = false, warned_no_flow = false, warned_camera = false;
  bool warned_bad_track = false, warned_latency = false, warned_no_mask = false;
  /* Per-frame scratch, reused. */
  std::vector<locomotion::FlowField> flows;
  locomotion::ForegroundMask fg; /* bgsub's mask, copied (with a silhouette weight) */
  std::vector<locomotion::TrackObservation> observations;
  std::vector<GstLocoState> states;
  std::vector<locomotion::DecodedFrame> decided;
};

struct _GstLocomotionDecode {
  GstElement parent;
  GstPad *sinkpad, *srcpad;
  GstLocomotionDecodePrivate *priv;
};

#define gst_locomotion_decode_parent_class parent_class
G_DEFINE_TYPE (GstLocomotionDecode, gst_locomotion_decode, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE (
    locomotiondecode, "locomotiondecode", GST_RANK_NONE, GST_TYPE_LOCOMOTION_DECODE);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE (
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE (
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS ("video/x-raw(ANY)"));

static void gst_locomotion_decode_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec);
static void gst_locomotion_decode_get_property (
    GObject *object, guint prop_id, GValue *value, GParamSpec *pspec);
static void gst_locomotion_decode_finalize (GObject *object);
static GstStateChangeReturn gst_locomotion_decode_change_state (
    GstElement *element, GstStateChange transition);
static GstFlowReturn gst_locomotion_decode_chain (GstPad *pad, GstObject *parent, GstBuffer *buf);
static gboolean gst_locomotion_decode_sink_event (GstPad *pad, GstObject *parent, GstEvent *event);
static gboolean gst_locomotion_decode_src_query (GstPad *pad, GstObject *parent, GstQuery *query);
static gboolean gst_locomotion_decode_sink_query (GstPad *pad, GstObject *parent, GstQuery *query);

static void
gst_locomotion_decode_class_init (GstLocomotionDecodeClass *klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  const GParamFlags flags = (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
  const GParamFlags ready = (GParamFlags)(flags | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_locomotion_decode_set_property;
  gobject_class->get_property = gst_locomotion_decode_get_property;
  gobject_class->finalize = gst_locomotion_decode_finalize;

  /**
   * GstLocomotionDecode:model:
   *
   * The locomotion model file.
   */
  g_object_class_install_property (gobject_class, PROP_MODEL,
      g_param_spec_string ("model", "Model file",
          "Locomotion model (JSON, written by locomotion-model build from BVH motion capture); "
          "unset: the default model built from CMU motion capture, installed "
          "in " LOCOMOTION_DATADIR " (or in $GST_LOCOMOTION_DATADIR, for an install staged "
          "elsewhere)",
          NULL, ready));
  /**
   * GstLocomotionDecode:camera:
   *
   * A camera file overriding the camera humantrack used.
   */
  g_object_class_install_property (gobject_class, PROP_CAMERA,
      g_param_spec_string ("camera", "Camera file",
          "Camera calibration file (as humantrack's camera property); unset: the camera that "
          "humantrack upstream announces, else a default camera 4 m up, tilted 25 degrees down",
          NULL, ready));
  /**
   * GstLocomotionDecode:framerate:
   *
   * The true frame rate, where neither humantrack nor the caps say it right.
   */
  g_object_class_install_property (gobject_class, PROP_FRAMERATE,
      gst_param_spec_fraction ("framerate", "Frame rate",
          "The rate at which the frames were captured (sets the gait phase rate per frame); "
          "0/1: humantrack's framerate, else the caps",
          0, 1, G_MAXINT, 1, 0, 1, ready));
  /**
   * GstLocomotionDecode:latency:
   *
   * Frames a decision waits for later evidence.
   */
  g_object_class_install_property (gobject_class, PROP_LATENCY,
      g_param_spec_uint ("latency", "Latency",
          "Frames each buffer is held so that its decision sees the frames after it (fixed-lag "
          "Viterbi); added to the pipeline latency. 0: the filtered estimate, no delay. Held "
          "buffers are whole video frames, so at most 3 s of the capture rate (and never less "
          "than 12 frames) are held: a larger value is lowered to that, with a warning",
          0, 10000, DEFAULT_PROP_LATENCY, ready));
  /**
   * GstLocomotionDecode:sigma:
   *
   * Spread of the template distance.
   */
  g_object_class_install_property (gobject_class, PROP_SIGMA,
      g_param_spec_double ("sigma", "Sigma",
          "Standard deviation of the Gaussian likelihood of the motion-template distance (of "
          "standing's still template too, with stand-template=true); with stand-template=false "
          "it alone sets how well the templates must match before a person counts as moving "
          "(smaller: stricter)",
          0.01, 10.0, DEFAULT_PROP_SIGMA, ready));
  /**
   * GstLocomotionDecode:speed-prior:
   *
   * Whether the body's ground speed weighs in.
   */
  g_object_class_install_property (gobject_class, PROP_SPEED_PRIOR,
      g_param_spec_boolean ("speed-prior", "Speed prior",
          "Weigh the tracked ground speed by the published walking and running speed "
          "distributions; false for treadmill footage, where the body does not move (with bgsub "
          "in-place-time); without it a track slower than 0.3 m/s, whose heading is noise, is "
          "matched facing 16 directions and decoded and reported facing the best fit",
          DEFAULT_PROP_SPEED_PRIOR, ready));
  /**
   * GstLocomotionDecode:speed-window:
   *
   * Width of the centred window the speed prior's speed is measured over.
   */
  g_object_class_install_property (gobject_class, PROP_SPEED_WINDOW,
      g_param_spec_double ("speed-window", "Speed window",
          "Seconds, centred on the decided frame, over which the person's speed is measured from "
          "the track's ground positions (least squares) for the speed prior, so that stops and "
          "starts are decided when they happen rather than when the tracker's filtered speed "
          "follows; half of it is capped by latency. 0 (or latency=0): the tracker's speed",
          0.0, 10.0, DEFAULT_PROP_SPEED_WINDOW, ready));
  /**
   * GstLocomotionDecode:speed-weight:
   *
   * How much the speed prior counts against the templates in each frame.
   */
  g_object_class_install_property (gobject_class, PROP_SPEED_WEIGHT,
      g_param_spec_double ("speed-weight", "Speed weight",
          "Exponent of the speed prior in each frame's likelihood. A speed measured over the "
          "speed window is nearly the same number in consecutive frames: at 1 it is counted in "
          "full every frame and outvotes the legs' motion (a slow jog is decided a walk, a slow "
          "stroll a stand); at the default the legs decide where the speed is ambiguous and the "
          "speed only where it is not; 0 is speed-prior=false",
          0.0, 10.0, DEFAULT_PROP_SPEED_WEIGHT, ready));
  /**
   * GstLocomotionDecode:stand-template:
   *
   * Whether standing is scored by a template of its own.
   */
  g_object_class_install_property (gobject_class, PROP_STAND_TEMPLATE,
      g_param_spec_boolean ("stand-template", "Stand template",
          "Score standing by its own template, a still person (the legs' flow against zero, "
          "with the same sigma), so that legs that move count against standing even where no "
          "walking or running template fits well; false: P(observation | stand) = 1 as in the "
          "paper",
          DEFAULT_PROP_STAND_TEMPLATE, ready));
  /**
   * GstLocomotionDecode:json-location:
   *
   * JSON Lines file of the streaming decisions.
   */
  g_object_class_install_property (gobject_class, PROP_JSON_LOCATION,
      g_param_spec_string ("json-location", "JSON Lines file",
          "Write one JSON line per frame (frame, pts, and per track id, bbox, ground, height, "
          "speed, heading, mode, phase, state, confidence, phi, joints2d, joints3d) as frames "
          "leave; unset: none",
          NULL, ready));
  /**
   * GstLocomotionDecode:offline-json-location:
   *
   * JSON Lines file of the whole-sequence decoding.
   */
  g_object_class_install_property (gobject_class, PROP_OFFLINE_JSON_LOCATION,
      g_param_spec_string ("offline-json-location", "Offline JSON Lines file",
          "At EOS, write every frame decoded on each track's best path over its whole life "
          "(as json-location's lines); unset: none",
          NULL, ready));
  /**
   * GstLocomotionDecode:smooth-phase:
   *
   * Linear phase fit of the offline output.
   */
  g_object_class_install_property (gobject_class, PROP_SMOOTH_PHASE,
      g_param_spec_boolean ("smooth-phase", "Smooth phase",
          "In the whole-sequence outputs (offline-json-location, bvh-location), fit the phase of "
          "each walk or run segment linearly (the paper's Sec. 2.4, by lines through windows of "
          "about two cycles) and interpolate the poses at the fitted phase",
          DEFAULT_PROP_SMOOTH_PHASE, ready));
  /**
   * GstLocomotionDecode:bvh-location:
   *
   * BVH files of the tracks' recovered motion.
   */
  g_object_class_install_property (gobject_class, PROP_BVH_LOCATION,
      g_param_spec_string ("bvh-location", "BVH file pattern",
          "At EOS, write each track's recovered motion (root along its ground path, joints of "
          "the decoded poses) as BVH; %u in the name is replaced by the track id (without %u, "
          "-ID is put before the extension); unset: none",
          NULL, ready));
  /**
   * GstLocomotionDecode:silhouette-weight:
   *
   * How much the legs' silhouette counts for the phase of a person walking along the line of
   * sight.
   */
  g_object_class_install_property (gobject_class, PROP_SILHOUETTE_WEIGHT,
      g_param_spec_double ("silhouette-weight", "Silhouette weight",
          "Weight of the silhouette term: the foreground of bgsub's mask over the legs' box "
          "against each phase's template silhouette (feet apart or together, which foot is "
          "lower), for the phase only, never the mode. It counts this much walking toward or "
          "away from the camera, where the legs' flow is small, and falls with the cosine "
          "squared of the angle between heading and line of sight to nothing side-on; 0: off "
          "(the mask is not read)",
          0.0, 100.0, DEFAULT_PROP_SILHOUETTE_WEIGHT, ready));
  /**
   * GstLocomotionDecode:heading-search:
   *
   * How far (degrees) the templates are also turned from the tracker's heading.
   */
  g_object_class_install_property (gobject_class, PROP_HEADING_SEARCH,
      g_param_spec_double ("heading-search", "Heading search",
          "Also draw the templates turned this many degrees either way from the tracker's "
          "heading, and take each frame's evidence at the heading whose best template fits the "
          "legs' flow best: the tracker's heading, from its filtered velocity, is 8-12 degrees "
          "off on average (23-40 at the 90th percentile) for people walking toward or away from "
          "the camera. Costs two more "
          "template matches per track and frame; 0: the tracker's heading only",
          0.0, 45.0, DEFAULT_PROP_HEADING_SEARCH, ready));
  /**
   * GstLocomotionDecode:heading-search-time:
   *
   * How long (seconds) each searched heading's fit is averaged before one is taken.
   */
  g_object_class_install_property (gobject_class, PROP_HEADING_SEARCH_TIME,
      g_param_spec_double ("heading-search-time", "Heading search time",
          "With heading-search, each heading's best template fit is averaged over about this "
          "many seconds (an exponential average) and the frame's evidence is taken at the "
          "heading of the lowest average. Chosen afresh each frame (0), the heading follows the "
          "noise of the fits and the decoded phase can stall or swap the legs with it",
          0.0, 10.0, DEFAULT_PROP_HEADING_SEARCH_TIME, ready));

  gst_element_class_set_static_metadata (element_class, "Locomotion decoder", "Analyzer/Video",
      "Decodes walk, run or stand, the gait phase and the 3D pose of each tracked person from "
      "motion templates and Viterbi in a hierarchical state machine",
      "gst-locomotion developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);
  element_class->change_state = GST_DEBUG_FUNCPTR (gst_locomotion_decode_change_state);

  GST_DEBUG_CATEGORY_INIT (
      gst_locomotion_decode_debug, "locomotiondecode", 0, "Locomotion decoder");
}

static void
gst_locomotion_decode_init (GstLocomotionDecode *self)
{
  self->priv = new GstLocomotionDecodePrivate ();
  gst_video_info_init (&self->priv->info);
  gst_segment_init (&self->priv->segment, GST_FORMAT_TIME);

  self->sinkpad = gst_pad_new_from_static_template (&sink_template, "sink");
  gst_pad_set_chain_function (self->sinkpad, GST_DEBUG_FUNCPTR (gst_locomotion_decode_chain));
  gst_pad_set_event_function (self->sinkpad, GST_DEBUG_FUNCPTR (gst_locomotion_decode_sink_event));
  gst_pad_set_query_function (self->sinkpad, GST_DEBUG_FUNCPTR (gst_locomotion_decode_sink_query));
  GST_PAD_SET_PROXY_CAPS (self->sinkpad);
  gst_element_add_pad (GST_ELEMENT (self), self->sinkpad);

  self->srcpad = gst_pad_new_from_static_template (&src_template, "src");
  gst_pad_set_query_function (self->srcpad, GST_DEBUG_FUNCPTR (gst_locomotion_decode_src_query));
  GST_PAD_SET_PROXY_CAPS (self->srcpad);
  GST_PAD_SET_PROXY_SCHEDULING (self->srcpad);
  gst_element_add_pad (GST_ELEMENT (self), self->srcpad);
}

static void
gst_locomotion_decode_finalize (GObject *object)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (object);
  for (GstMiniObject *o : self->priv->held)
    gst_mini_object_unref (o);
  gst_clear_caps (&self->priv->caps);
  delete self->priv;
  self->priv = nullptr;
  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static void
set_path (std::string &to, const GValue *value)
{
  const gchar *s = g_value_get_string (value);
  to = s ? s : "";
}

static void
get_path (const std::string &from, GValue *value)
{
  g_value_set_string (value, from.empty () ? NULL : from.c_str ());
}

static void
gst_locomotion_decode_set_property (
    GObject *object, guint prop_id, const GValue *value, GParamSpec *pspec)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (object);
  GstLocomotionDecodePrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MODEL:
      set_path (p->model_path, value);
      break;
    case PROP_CAMERA:
      set_path (p->camera_path, value);
      break;
    case PROP_FRAMERATE:
      p->fps_n = gst_value_get_fraction_numerator (value);
      p->fps_d = gst_value_get_fraction_denominator (value);
      break;
    case PROP_LATENCY:
      p->latency = g_value_get_uint (value);
      break;
    case PROP_SIGMA:
      p->sigma = g_value_get_double (value);
      break;
    case PROP_SPEED_PRIOR:
      p->speed_prior = g_value_get_boolean (value);
      break;
    case PROP_SPEED_WINDOW:
      p->speed_window = g_value_get_double (value);
      break;
    case PROP_SPEED_WEIGHT:
      p->speed_weight = g_value_get_double (value);
      break;
    case PROP_STAND_TEMPLATE:
      p->stand_template = g_value_get_boolean (value);
      break;
    case PROP_JSON_LOCATION:
      set_path (p->json_path, value);
      break;
    case PROP_OFFLINE_JSON_LOCATION:
      set_path (p->offline_path, value);
      break;
    case PROP_SMOOTH_PHASE:
      p->smooth_phase = g_value_get_boolean (value);
      break;
    case PROP_BVH_LOCATION:
      set_path (p->bvh_path, value);
      break;
    case PROP_SILHOUETTE_WEIGHT:
      p->silhouette_weight = g_value_get_double (value);
      break;
    case PROP_HEADING_SEARCH:
      p->heading_search = g_value_get_double (value);
      break;
    case PROP_HEADING_SEARCH_TIME:
      p->heading_search_time = g_value_get_double (value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_locomotion_decode_get_property (
    GObject *object, guint prop_id, GValue *value, GParamSpec *pspec)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (object);
  GstLocomotionDecodePrivate *p = self->priv;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_MODEL:
      get_path (p->model_path, value);
      break;
    case PROP_CAMERA:
      get_path (p->camera_path, value);
      break;
    case PROP_FRAMERATE:
      gst_value_set_fraction (value, p->fps_n, p->fps_d);
      break;
    case PROP_LATENCY:
      g_value_set_uint (value, p->latency);
      break;
    case PROP_SIGMA:
      g_value_set_double (value, p->sigma);
      break;
    case PROP_SPEED_PRIOR:
      g_value_set_boolean (value, p->speed_prior);
      break;
    case PROP_SPEED_WINDOW:
      g_value_set_double (value, p->speed_window);
      break;
    case PROP_SPEED_WEIGHT:
      g_value_set_double (value, p->speed_weight);
      break;
    case PROP_STAND_TEMPLATE:
      g_value_set_boolean (value, p->stand_template);
      break;
    case PROP_JSON_LOCATION:
      get_path (p->json_path, value);
      break;
    case PROP_OFFLINE_JSON_LOCATION:
      get_path (p->offline_path, value);
      break;
    case PROP_SMOOTH_PHASE:
      g_value_set_boolean (value, p->smooth_phase);
      break;
    case PROP_BVH_LOCATION:
      get_path (p->bvh_path, value);
      break;
    case PROP_SILHOUETTE_WEIGHT:
      g_value_set_double (value, p->silhouette_weight);
      break;
    case PROP_HEADING_SEARCH:
      g_value_set_double (value, p->heading_search);
      break;
    case PROP_HEADING_SEARCH_TIME:
      g_value_set_double (value, p->heading_search_time);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* Opens an output file at start, so that a bad path fails the pipeline before any frame. */
static bool
gst_locomotion_decode_open (
    GstLocomotionDecode *self, std::ofstream &out, const std::string &path, const char *what)
{
  if (path.empty ())
    return true;
  out.open (path, std::ios::out | std::ios::trunc);
  if (!out) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE,
        ("Cannot open the %s file \"%s\" for writing.", what, path.c_str ()),
        ("Check that the folder exists and is writable, or unset the property."));
    return false;
  }
  return true;
}

/* The offline output is written under a temporary name beside its own, renamed over it at EOS:
 * a pipeline killed or stopped before leaves no half-written file under the name asked for.
 * Opened at start; again after an EOS when more whole-sequence decoding follows (a seek back),
 * then starting with what the finished file holds, so that it keeps every pass. */
static bool
gst_locomotion_decode_open_offline (GstLocomotionDecode *self, bool resume)
{
  GstLocomotionDecodePrivate *p = self->priv;
  if (p->offline_file.empty () || p->offline.is_open ())
    return true;
  /* Unique per process and element, so that two writers never share one. */
  static std::atomic<unsigned> serial{ 0 };
  const std::string tmp = p->offline_file + ".partial-" + std::to_string (getpid ()) + "-" +
                          std::to_string (serial.fetch_add (1));
  p->offline.open (tmp, std::ios::out | std::ios::trunc | std::ios::binary);
  if (p->offline && resume) {
    std::ifstream done (p->offline_file, std::ios::binary);
    if (done && done.peek () != std::ifstream::traits_type::eof ())
      p->offline << done.rdbuf ();
  }
  if (!p->offline) {
    const int err = errno;
    if (p->offline.is_open ())
      p->offline.close ();
    g_unlink (tmp.c_str ());
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE,
        ("Cannot open the offline JSON Lines file \"%s\" for writing.", p->offline_file.c_str ()),
        ("Could not create \"%s\" beside it (%s): check that the folder exists and is "
         "writable, or unset the property.",
            tmp.c_str (), g_strerror (err)));
    return false;
  }
  p->offline_tmp = tmp;
  return true;
}

/* Closes the offline output and removes its temporary file: the stream did not end. */
static void
gst_locomotion_decode_drop_offline (GstLocomotionDecodePrivate *p)
{
  if (p->offline.is_open ())
    p->offline.close ();
  if (!p->offline_tmp.empty ())
    g_unlink (p->offline_tmp.c_str ());
  p->offline_tmp.clear ();
}

/* At EOS: the offline output, complete, takes its name. */
static bool
gst_locomotion_decode_finish_offline (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  if (!p->offline.is_open ())
    return true;
  p->offline.close ();
  const bool written = !p->offline.fail ();
  const int err = errno;
  if (!written || g_rename (p->offline_tmp.c_str (), p->offline_file.c_str ()) != 0) {
    const int rename_err = written ? errno : err;
    GST_ELEMENT_ERROR (self, RESOURCE, WRITE,
        ("Cannot write the offline JSON Lines file \"%s\".", p->offline_file.c_str ()),
        ("%s \"%s\" failed (%s): the disk may be full or the folder read-only; free space or "
         "set offline-json-location elsewhere.",
            written ? "Renaming" : "Writing", p->offline_tmp.c_str (), g_strerror (rename_err)));
    gst_locomotion_decode_drop_offline (p);
    return false;
  }
  p->offline_tmp.clear ();
  return true;
}

/* The BVH files are written at EOS; their folder is checked at start, so that a bad path fails
 * before the stream is processed. */
static bool
gst_locomotion_decode_check_bvh (GstLocomotionDecode *self, const std::string &pattern)
{
  if (pattern.empty ())
    return true;
  const std::string example = locomotion::bvh_track_path (pattern, 1);
  gchar *dir = g_path_get_dirname (example.c_str ());
  const bool is_dir = g_file_test (dir, G_FILE_TEST_IS_DIR);
  const bool writable = is_dir && g_access (dir, W_OK) == 0;
  if (!writable)
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_WRITE,
        ("Cannot write the BVH files \"%s\" (e.g. \"%s\").", pattern.c_str (), example.c_str ()),
        ("The folder \"%s\" %s: create it, or set bvh-location elsewhere or unset it.", dir,
            is_dir ? "is not writable" : "does not exist"));
  g_free (dir);
  return writable;
}

/* The locomotion model's measures must be a person's: a model file that says otherwise (a
 * walking speed of 1e308 m/s) would decode nonsense. Returns what is wrong, or "". */
static std::string
gst_locomotion_decode_check_model (const locomotion::LocomotionModel &m)
{
  struct Range {
    const char *what;
    double value, lo, hi;
    const char *unit;
  };
  const Range ranges[] = {
    { "walking cycle", m.cycle_duration (locomotion::Mode::Walk), 0.3, 3.0, "s" },
    { "running cycle", m.cycle_duration (locomotion::Mode::Run), 0.2, 2.0, "s" },
    { "walking speed", m.speed (locomotion::Mode::Walk), 0.1, 4.0, "m/s" },
    { "running speed", m.speed (locomotion::Mode::Run), 0.5, 12.0, "m/s" },
    { "walking stride", m.stride_length (locomotion::Mode::Walk), 0.1, 4.0, "m" },
    { "running stride", m.stride_length (locomotion::Mode::Run), 0.2, 8.0, "m" },
    { "standing drift", m.speed (locomotion::Mode::Stand), 0.0, 1.0, "m/s" },
    { "stature", m.height (), 0.5, 2.5, "m" },
  };
  for (const Range &r : ranges)
    if (!(r.value >= r.lo && r.value <= r.hi)) {
      gchar *text = g_strdup_printf ("its %s is %g %s, not a person's (%g to %g %s)", r.what,
          r.value, r.unit, r.lo, r.hi, r.unit);
      std::string out = text;
      g_free (text);
      return out;
    }
  return "";
}

/* Loads the model, the camera file and opens the outputs. */
static bool
gst_locomotion_decode_start (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  GST_OBJECT_LOCK (self);
  std::string model_path = p->model_path;
  const std::string camera_path = p->camera_path, json_path = p->json_path;
  const std::string offline_path = p->offline_path, bvh_path = p->bvh_path;
  GST_OBJECT_UNLOCK (self);

  if (model_path.empty ()) {
    /* GST_LOCOMOTION_DATADIR: an install staged elsewhere than its prefix (a package being
     * built, a destdir) or moved. */
    const gchar *env_dir = g_getenv ("GST_LOCOMOTION_DATADIR");
    const std::string env_model =
        env_dir && *env_dir ? std::string (env_dir) + "/locomotion-model.json" : std::string ();
    const bool from_build = gst_locomotion_decode_from_build_tree (self);
    std::string looked;
    for (const std::string &candidate : { env_model, std::string (installed_model),
             std::string (from_build ? source_model : "") }) {
      if (candidate.empty ())
        continue;
      if (g_file_test (candidate.c_str (), G_FILE_TEST_IS_REGULAR)) {
        model_path = candidate;
        break;
      }
      looked += (looked.empty () ? "" : ", ") + candidate;
    }
    if (model_path.empty ()) {
      GST_ELEMENT_ERROR (self, RESOURCE, NOT_FOUND, ("The default locomotion model is missing."),
          ("Looked for %s; install gst-locomotion, set GST_LOCOMOTION_DATADIR to the folder "
           "that holds locomotion-model.json, or set model=FILE.",
              looked.c_str ()));
      return false;
    }
  }
  try {
    p->model = std::make_unique<locomotion::LocomotionModel> (
        locomotion::LocomotionModel::load (model_path));
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
        ("Cannot use the locomotion model \"%s\".", model_path.c_str ()), ("%s", e.what ()));
    return false;
  }
  const std::string wrong = gst_locomotion_decode_check_model (*p->model);
  if (!wrong.empty ()) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
        ("The locomotion model \"%s\" is not a human one.", model_path.c_str ()),
        ("%s: rebuild it with locomotion-model build, or unset model for the default one.",
            wrong.c_str ()));
    p->model.reset ();
    return false;
  }
  GST_INFO_OBJECT (self, "model %s", model_path.c_str ());
  p->own_camera.reset ();
  if (!camera_path.empty ()) {
    try {
      p->own_camera = std::make_unique<locomotion::Camera> (locomotion::Camera::load (camera_path));
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
          ("Cannot use camera file \"%s\".", camera_path.c_str ()), ("%s", e.what ()));
      return false;
    }
  }
  p->json_file = json_path;
  p->offline_file = offline_path;
  if (!gst_locomotion_decode_open (self, p->json, json_path, "JSON Lines") ||
      !gst_locomotion_decode_open_offline (self, false) ||
      !gst_locomotion_decode_check_bvh (self, bvh_path)) {
    /* Closed again, so that a later start opens them afresh. */
    if (p->json.is_open ())
      p->json.close ();
    gst_locomotion_decode_drop_offline (p);
    return false;
  }
  return true;
}

static void
gst_locomotion_decode_drop_held (GstLocomotionDecodePrivate *p)
{
  for (GstMiniObject *o : p->held)
    gst_mini_object_unref (o);
  p->held.clear ();
}

static void
gst_locomotion_decode_stop (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  const bool had_frames = p->decoder != nullptr;
  gst_locomotion_decode_drop_held (p);
  p->decoder.reset ();
  p->camera.reset ();
  p->upstream_camera.reset ();
  p->upstream_fps_n = 0;
  p->have_info = false;
  gst_clear_caps (&p->caps);
  p->frame = 0;
  p->renumber = false;
  gst_segment_init (&p->segment, GST_FORMAT_TIME);
  p->first_frame = 0;
  p->pts_of_frame.clear ();
  p->missing_frames.clear ();
  p->last_pts = GST_CLOCK_TIME_NONE;
  p->last_observations.clear ();
  p->last_mode.clear ();
  p->warned_no_tracks = p->warned_no_flow = p->warned_camera = p->warned_bad_track = false;
  p->warned_no_mask = false;
  p->warned_latency = false;
  if (p->json.is_open ())
    p->json.close ();
  if (p->offline.is_open () && had_frames)
    GST_ELEMENT_WARNING (self, RESOURCE, WRITE,
        ("locomotiondecode stopped before EOS: \"%s\" was not written.", p->offline_file.c_str ()),
        ("The whole-sequence outputs (offline-json-location, bvh-location) are written at EOS; "
         "send EOS before stopping the pipeline (gst-launch-1.0 -e)."));
  gst_locomotion_decode_drop_offline (p);
}

static GstStateChangeReturn
gst_locomotion_decode_change_state (GstElement *element, GstStateChange transition)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (element);
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED && !gst_locomotion_decode_start (self))
    return GST_STATE_CHANGE_FAILURE;
  GstStateChangeReturn ret = GST_ELEMENT_CLASS (parent_class)->change_state (element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY)
    gst_locomotion_decode_stop (self);
  return ret;
}

/* The frame rate in use: the property, else humantrack's, else the caps'; 0 if none. *from
 * names where it came from. */
static double
gst_locomotion_decode_fps (GstLocomotionDecode *self, const char **from = nullptr)
{
  GstLocomotionDecodePrivate *p = self->priv;
  GST_OBJECT_LOCK (self);
  const gint n = p->fps_n, d = p->fps_d;
  GST_OBJECT_UNLOCK (self);
  const char *where = "";
  double fps = 0;
  if (n > 0) {
    fps = (double)n / d;
    where = "locomotiondecode's framerate property";
  } else if (p->upstream_fps_n > 0) {
    fps = (double)p->upstream_fps_n / p->upstream_fps_d;
    where = "humantrack's framerate property";
  } else if (p->have_info && GST_VIDEO_INFO_FPS_N (&p->info) > 0) {
    fps = (double)GST_VIDEO_INFO_FPS_N (&p->info) / GST_VIDEO_INFO_FPS_D (&p->info);
    where = "the caps";
  }
  if (from)
    *from = where;
  return fps;
}

/* The frames actually held for a requested latency at a capture rate (0: not known yet, taken
 * as 30 fps). */
static guint
gst_locomotion_decode_lag (guint requested, double fps)
{
  const double rate = fps > 0 ? fps : 30.0;
  const guint most = std::max<guint> (
      DEFAULT_PROP_LATENCY, (guint)std::ceil (MAX_LATENCY_SECONDS * std::min (rate, 1000.0)));
  return std::min (requested, most);
}

/* Builds the decoder for the negotiated frame size; false after posting an error. */
static bool
gst_locomotion_decode_setup (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  if (!p->have_info) {
    GST_ELEMENT_ERROR (
        self, CORE, NEGOTIATION, ("locomotiondecode got a buffer before caps."), (NULL));
    return false;
  }
  const cv::Size size (GST_VIDEO_INFO_WIDTH (&p->info), GST_VIDEO_INFO_HEIGHT (&p->info));
  const char *fps_from = "";
  p->fps = gst_locomotion_decode_fps (self, &fps_from);
  if (!(p->fps > 0)) {
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("locomotiondecode does not know the frame rate."),
        ("Neither the caps nor humantrack give one: set framerate=N/D."));
    return false;
  }
  if (p->fps > MAX_CAPTURE_FPS) {
    GST_ELEMENT_ERROR (self, RESOURCE, SETTINGS,
        ("locomotiondecode got a frame rate of %.6g fps, not a capture rate.", p->fps),
        ("The rate came from %s; above %d fps the legs move under a pixel between frames and "
         "the gait phases cannot advance. Set framerate=N/D (on humantrack or here) to the rate "
         "the camera captured at.",
            fps_from, MAX_CAPTURE_FPS));
    return false;
  }
  try {
    const locomotion::Camera *base =
        p->own_camera ? p->own_camera.get () : p->upstream_camera.get ();
    if (base) {
      p->camera = std::make_unique<locomotion::Camera> (base->resized (size));
    } else {
      if (!p->warned_camera)
        GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS, ("locomotiondecode has no camera."),
            ("No humantrack upstream announced one and camera is unset: using a default camera "
             "4 m up, tilted 25 degrees down; set camera=FILE."));
      p->warned_camera = true;
      p->camera = std::make_unique<locomotion::Camera> (locomotion::Camera::from_simple (
          { size.width, size.height, 600.0 * size.width / 640.0, 4.0, 25.0, 0.0, 0.0 }));
    }
    locomotion::DecoderParams params;
    GST_OBJECT_LOCK (self);
    const guint requested = p->latency;
    params.sigma = p->sigma;
    params.speed.enabled = p->speed_prior;
    params.speed_window_s = p->speed_window;
    params.speed.weight = p->speed_weight;
    params.silhouette_weight = p->silhouette_weight;
    params.heading_search_deg = p->heading_search;
    params.heading_search_time_s = p->heading_search_time;
    params.stand = p->stand_template ? locomotion::StandLikelihood::StillTemplate
                                     : locomotion::StandLikelihood::Fixed;
    params.keep_sequence = !p->offline_path.empty () || !p->bvh_path.empty ();
    GST_OBJECT_UNLOCK (self);
    const guint hold = gst_locomotion_decode_lag (requested, p->fps);
    params.latency = (int)hold;
    if (hold < requested && !p->warned_latency) {
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
          ("locomotiondecode holds %u frames, not latency=%u.", hold, requested),
          ("Each held frame is a whole video frame in memory; %u frames at %.3g fps are %.0f s. "
           "A fixed-lag decision gains nothing after a few gait cycles: at most %g s (%u "
           "frames) are held. Set latency=%u or less to silence this.",
              requested, p->fps, requested / p->fps, MAX_LATENCY_SECONDS, hold, hold));
      p->warned_latency = true;
    }
    p->decoder =
        std::make_unique<locomotion::LocomotionDecoder> (*p->model, *p->camera, p->fps, params);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (
        self, LIBRARY, SETTINGS, ("locomotiondecode cannot start decoding."), ("%s", e.what ()));
    return false;
  }
  /* The delay in time is the held frames at the stream's own rate (which may differ from the
   * capture rate the gait runs at); the pipeline is told when it changes. */
  const int lag = p->decoder->params ().latency;
  GstClockTime delay = 0;
  if (lag > 0 && GST_VIDEO_INFO_FPS_N (&p->info) > 0)
    delay = gst_util_uint64_scale (
        lag, GST_SECOND * GST_VIDEO_INFO_FPS_D (&p->info), GST_VIDEO_INFO_FPS_N (&p->info));
  else if (lag > 0)
    delay = (GstClockTime)std::llround (lag * GST_SECOND / p->fps);
  GST_OBJECT_LOCK (self);
  const bool changed = p->latency_time != delay;
  p->latency_time = delay;
  GST_OBJECT_UNLOCK (self);
  if (changed)
    gst_element_post_message (GST_ELEMENT (self), gst_message_new_latency (GST_OBJECT (self)));
  p->first_frame = p->frame;
  p->pts_of_frame.clear ();
  GST_INFO_OBJECT (
      self, "decoding at %.3f fps, latency %d frames", p->fps, p->decoder->params ().latency);
  return true;
}

/* With a silhouette weight: bgsub's mask of this buffer into p->fg (its storage reused), TRUE
 * when there is one. */
static bool
gst_locomotion_decode_read_mask (GstLocomotionDecode *self, GstBuffer *buf)
{
  GstLocomotionDecodePrivate *p = self->priv;
  if (!(p->decoder->params ().silhouette_weight > 0))
    return false;
  const GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta (buf);
  GstMapInfo map = GST_MAP_INFO_INIT;
  if (!meta || !meta->mask || !gst_buffer_map (meta->mask, &map, GST_MAP_READ)) {
    if (!p->warned_no_mask)
      GST_ELEMENT_WARNING (self, STREAM, FAILED, ("locomotiondecode got no foreground mask."),
          ("silhouette-weight is set but the buffer has no GstLocoMaskMeta: put bgsub before "
           "locomotiondecode. The phase is decided from the flow alone."));
    p->warned_no_mask = true;
    return false;
  }
  bool ok = map.size >= (gsize)meta->mask_stride * meta->mask_height;
  if (ok) {
    cv::Mat ((int)meta->mask_height, (int)meta->mask_width, CV_8UC1, map.data, meta->mask_stride)
        .copyTo (p->fg.mask);
    gdouble sx = 1, sy = 1;
    gst_loco_mask_meta_get_scale (meta, &sx, &sy);
    p->fg.scale_x = sx;
    p->fg.scale_y = sy;
  }
  gst_buffer_unmap (meta->mask, &map);
  return ok;
}

/* The observations of this buffer's confirmed and lost tracks. */
static void
gst_locomotion_decode_observe (GstLocomotionDecode *self, GstBuffer *buf)
{
  GstLocomotionDecodePrivate *p = self->priv;
  p->observations.clear ();
  const GstLocoTrackMeta *tracks = gst_buffer_get_loco_track_meta (buf);
  if (!tracks) {
    if (!p->warned_no_tracks)
      GST_ELEMENT_WARNING (self, STREAM, FAILED, ("locomotiondecode got frames without tracks."),
          ("No GstLocoTrackMeta on the buffer: put bgsub ! humantrack ! motionflow before "
           "locomotiondecode. Frames pass on undecoded."));
    p->warned_no_tracks = true;
    return;
  }
  const GstLocoFlowMeta *flow = gst_buffer_get_loco_flow_meta (buf);
  if (!flow && tracks->n_tracks > 0 && !p->warned_no_flow) {
    GST_ELEMENT_WARNING (self, STREAM, FAILED, ("locomotiondecode got tracks without flow."),
        ("No GstLocoFlowMeta on the buffer: put motionflow before locomotiondecode. Without "
         "flow only the speed tells walking from standing."));
    p->warned_no_flow = true;
  }
  const bool have_mask = gst_locomotion_decode_read_mask (self, buf);
  GstMapInfo map = GST_MAP_INFO_INIT;
  const bool mapped = flow && flow->data && gst_buffer_map (flow->data, &map, GST_MAP_READ);
  if (p->flows.size () < tracks->n_tracks)
    p->flows.resize (tracks->n_tracks);
  for (guint i = 0; i < tracks->n_tracks; i++) {
    const GstLocoTrack &t = tracks->tracks[i];
    if (t.status == GST_LOCO_TRACK_TENTATIVE)
      continue;
    if (!loco_track_is_decodable (t)) {
      if (!p->warned_bad_track)
        GST_ELEMENT_WARNING (self, STREAM, FORMAT, ("locomotiondecode got a malformed track."),
            ("Track %u has a non-finite position, velocity, heading, height or box; it is left "
             "undecoded while so.",
                t.tracking_id));
      p->warned_bad_track = true;
      continue;
    }
    if (std::any_of (p->observations.begin (), p->observations.end (),
            [&] (const locomotion::TrackObservation &o) { return o.id == (int)t.tracking_id; }))
      continue; /* a repeated id: the first one counts */
    locomotion::TrackObservation o = loco_track_observation (t);
    const GstLocoFlowField *field = mapped ? gst_loco_flow_meta_find (flow, t.tracking_id) : NULL;
    locomotion::FlowField &f = p->flows[p->observations.size ()];
    if (field && loco_flow_field_from_meta (flow, map, (guint)(field - flow->fields), f))
      o.flow = &f;
    if (have_mask)
      o.mask = &p->fg;
    p->observations.push_back (o);
  }
  if (mapped)
    gst_buffer_unmap (flow->data, &map);
}

static void
gst_locomotion_decode_post_mode (GstLocomotionDecode *self, const locomotion::DecodedTrack &d,
    const char *previous, gint64 frame, GstClockTime pts)
{
  GstStructure *s = gst_structure_new ("locomotion-mode-changed", "id", G_TYPE_UINT,
      (guint)d.track.id, "frame", G_TYPE_INT64, frame, "timestamp", G_TYPE_UINT64, pts, "mode",
      G_TYPE_STRING, locomotion::mode_name (d.mode), "previous-mode", G_TYPE_STRING, previous,
      "state", G_TYPE_INT, d.state, "confidence", G_TYPE_DOUBLE, d.confidence, NULL);
  gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));
}

/* Whether a decided frame is one that was missing from the stream (it has no buffer); forgets
 * it then. */
static bool
gst_locomotion_decode_take_missing (GstLocomotionDecodePrivate *p, gint64 frame)
{
  if (p->missing_frames.empty () || p->missing_frames.front () != frame)
    return false;
  p->missing_frames.pop_front ();
  return true;
}

/* Pushes the held events before the decided frame, then the frame with its state meta. */
static GstFlowReturn
gst_locomotion_decode_release (GstLocomotionDecode *self, const locomotion::DecodedFrame &d)
{
  GstLocomotionDecodePrivate *p = self->priv;
  if (gst_locomotion_decode_take_missing (p, d.frame))
    return GST_FLOW_OK;
  while (!p->held.empty () && GST_IS_EVENT (p->held.front ())) {
    GstEvent *event = GST_EVENT (p->held.front ());
    p->held.pop_front ();
    gst_pad_push_event (self->srcpad, event);
  }
  if (p->held.empty ()) {
    GST_ELEMENT_ERROR (self, CORE, FAILED, ("locomotiondecode lost a held frame."),
        ("frame %" G_GINT64_FORMAT " was decided but no buffer waits for it", d.frame));
    return GST_FLOW_ERROR;
  }
  GstBuffer *buf = gst_buffer_make_writable (GST_BUFFER (p->held.front ()));
  p->held.pop_front ();
  const GstClockTime pts = GST_BUFFER_PTS (buf);

  p->states.clear ();
  for (const locomotion::DecodedTrack &t : d.tracks) {
    p->states.push_back (loco_state_to_meta (t));

    auto last = p->last_mode.find (t.track.id);
    if (last == p->last_mode.end () || last->second != t.mode) {
      gst_locomotion_decode_post_mode (self, t,
          last == p->last_mode.end () ? "none" : locomotion::mode_name (last->second), d.frame,
          pts);
      p->last_mode[t.track.id] = t.mode;
    }
  }
  /* Tracks gone from this frame start afresh if they come back. */
  for (auto it = p->last_mode.begin (); it != p->last_mode.end ();)
    it = std::any_of (d.tracks.begin (), d.tracks.end (),
             [&] (const locomotion::DecodedTrack &t) { return t.track.id == it->first; })
             ? std::next (it)
             : p->last_mode.erase (it);
  gst_buffer_add_loco_state_meta (buf, p->states.data (), p->states.size ());

  if (p->json.is_open ()) {
    /* The line and its end in one write, flushed: a process killed between frames leaves whole
     * lines only. */
    std::string line = locomotion::decoded_json_line (d,
        GST_CLOCK_TIME_IS_VALID (pts) ? std::optional<std::int64_t> ((gint64)pts) : std::nullopt);
    line += '\n';
    p->json.write (line.data (), (std::streamsize)line.size ());
    p->json.flush ();
    if (!p->json) {
      const int err = errno;
      gst_buffer_unref (buf);
      GST_ELEMENT_ERROR (self, RESOURCE, WRITE,
          ("Cannot write the JSON Lines file \"%s\".", p->json_file.c_str ()),
          ("Writing frame %" G_GINT64_FORMAT " failed (%s): the disk may be full; free space or "
           "set json-location elsewhere.",
              d.frame, g_strerror (err)));
      return GST_FLOW_ERROR;
    }
  }
  return gst_pad_push (self->srcpad, buf);
}

static GstFlowReturn
gst_locomotion_decode_release_all (
    GstLocomotionDecode *self, const std::vector<locomotion::DecodedFrame> &frames)
{
  GstLocomotionDecodePrivate *p = self->priv;
  GstFlowReturn ret = GST_FLOW_OK;
  for (const locomotion::DecodedFrame &d : frames) {
    if (ret == GST_FLOW_OK) {
      ret = gst_locomotion_decode_release (self, d);
      continue;
    }
    /* Downstream refused (flushing, error): the rest are dropped, in step with the decoder. */
    if (gst_locomotion_decode_take_missing (p, d.frame))
      continue;
    while (!p->held.empty () && GST_IS_EVENT (p->held.front ())) {
      gst_mini_object_unref (p->held.front ());
      p->held.pop_front ();
    }
    if (!p->held.empty ()) {
      gst_mini_object_unref (p->held.front ());
      p->held.pop_front ();
    }
  }
  return ret;
}

/* Whole-sequence outputs of what was decoded since the decoder started. */
static bool
gst_locomotion_decode_write_sequence (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  GST_OBJECT_LOCK (self);
  const bool smooth = p->smooth_phase;
  const std::string bvh = p->bvh_path;
  GST_OBJECT_UNLOCK (self);
  if (!p->decoder || !p->decoder->params ().keep_sequence)
    return true;
  std::vector<locomotion::DecodedFrame> frames;
  try {
    frames = p->decoder->whole_sequence (smooth);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Whole-sequence decoding failed: %s", e.what ()),
        ("The streaming results were written; unset offline-json-location and bvh-location to "
         "go without the whole-sequence ones, and report this with GST_DEBUG=locomotiondecode:5."));
    return false;
  }
  if (!gst_locomotion_decode_open_offline (self, true))
    return false;
  if (p->offline.is_open ()) {
    for (const locomotion::DecodedFrame &d : frames) {
      const size_t k = (size_t)(d.frame - p->first_frame);
      const gint64 pts = k < p->pts_of_frame.size () ? p->pts_of_frame[k] : -1;
      if (pts == -2)
        continue; /* missing from the stream: decoded, not a frame of the video */
      p->offline << locomotion::decoded_json_line (
                        d, pts >= 0 ? std::optional<std::int64_t> (pts) : std::nullopt)
                 << '\n';
    }
    p->offline.flush ();
    if (!p->offline) {
      const int err = errno;
      GST_ELEMENT_ERROR (self, RESOURCE, WRITE,
          ("Cannot write the offline JSON Lines file \"%s\".", p->offline_file.c_str ()),
          ("Writing failed (%s): the disk may be full; free space or set offline-json-location "
           "elsewhere.",
              g_strerror (err)));
      return false;
    }
  }
  if (!bvh.empty ()) {
    try {
      for (const locomotion::BvhTrackFile &f :
          locomotion::write_track_bvhs (bvh, *p->model, p->fps, frames))
        GST_INFO_OBJECT (self, "wrote %s (%zu frames)", f.path.c_str (), f.frames);
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR (self, RESOURCE, WRITE,
          ("Cannot write the BVH files \"%s\".", bvh.c_str ()), ("%s", e.what ()));
      return false;
    }
  }
  return true;
}

/* Whole-sequence outputs, before the decoder restarts and at EOS, where the offline file takes its
 * name. */
static bool
gst_locomotion_decode_write_offline (GstLocomotionDecode *self, bool at_eos)
{
  const bool ok = gst_locomotion_decode_write_sequence (self);
  return ok && (!at_eos || gst_locomotion_decode_finish_offline (self));
}

/* Decides and pushes every held frame (EOS, new caps or segment). */
static GstFlowReturn
gst_locomotion_decode_drain (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  GstFlowReturn ret = GST_FLOW_OK;
  if (p->decoder) {
    try {
      ret = gst_locomotion_decode_release_all (self, p->decoder->finish ());
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Decoding failed: %s", e.what ()),
          ("Check the model, the camera and that motionflow comes before locomotiondecode; if "
           "they are sound, report this with the pipeline and GST_DEBUG=locomotiondecode:5."));
      ret = GST_FLOW_ERROR;
    }
  }
  /* Events after the last frame. */
  while (!p->held.empty () && GST_IS_EVENT (p->held.front ())) {
    GstEvent *event = GST_EVENT (p->held.front ());
    p->held.pop_front ();
    gst_pad_push_event (self->srcpad, event);
  }
  gst_locomotion_decode_drop_held (p);
  return ret;
}

/* How long tracks coast through frames missing from the stream, and the gap after which the
 * decoder starts afresh rather than decode frames that never came (the tracker has dropped
 * everyone by then: humantrack drop-time is 3 s). */
#define MISSING_COAST_SECONDS 3.0
#define MISSING_RESTART_SECONDS 60.0

static void gst_locomotion_decode_restart (GstLocomotionDecode *self);

/* Frames missing before this buffer (a live source fell behind, or an element upstream answered
 * QoS by dropping them) are decoded as frames in which each track of the last frame went on at
 * its velocity, without flow: the phase moves on at its pace, the held frames keep their time,
 * and the speed keeps the mode (frames without any evidence let a walker's best path go
 * through standing, which costs it less than phase steps it cannot see: walk_turn_640 with half
 * its frames lost had 17 walking frames decided as standing). They have no buffer, so they are
 * never released, nor written to the JSON Lines. */
static GstFlowReturn
gst_locomotion_decode_fill_gap (GstLocomotionDecode *self, gint64 missing)
{
  GstLocomotionDecodePrivate *p = self->priv;
  const double rate = (double)GST_VIDEO_INFO_FPS_N (&p->info) / GST_VIDEO_INFO_FPS_D (&p->info);
  GST_DEBUG_OBJECT (self, "%" G_GINT64_FORMAT " frames missing before frame %" G_GINT64_FORMAT,
      missing, p->frame + missing);
  if (missing > MISSING_RESTART_SECONDS * rate) {
    gst_locomotion_decode_restart (self);
    p->frame += missing;
    p->last_observations.clear ();
    return gst_locomotion_decode_setup (self) ? GST_FLOW_OK : GST_FLOW_ERROR;
  }
  std::vector<locomotion::TrackObservation> &coasting = p->observations;
  GstFlowReturn ret = GST_FLOW_OK;
  for (gint64 j = 1; j <= missing && ret == GST_FLOW_OK; j++) {
    coasting.clear ();
    const double dt = j / p->fps;
    if (j <= MISSING_COAST_SECONDS * rate)
      for (locomotion::TrackObservation o : p->last_observations) {
        o.ground += o.velocity * dt;
        o.foot_px = cv::Point2d (NAN, NAN);
        o.flow = nullptr;
        o.mask = nullptr;
        coasting.push_back (o);
      }
    p->decoder->push (p->frame, coasting, p->decided);
    p->missing_frames.push_back (p->frame);
    if (p->decoder->params ().keep_sequence)
      p->pts_of_frame.push_back (-2);
    p->frame++;
    ret = gst_locomotion_decode_release_all (self, p->decided);
  }
  return ret;
}

static GstFlowReturn
gst_locomotion_decode_chain (GstPad *pad, GstObject *parent, GstBuffer *buf)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (parent);
  GstLocomotionDecodePrivate *p = self->priv;
  (void)pad;

  if (!p->decoder && !gst_locomotion_decode_setup (self)) {
    gst_buffer_unref (buf);
    return GST_FLOW_ERROR;
  }
  if (p->renumber) {
    /* After a flushing seek: the frame number of the stream position at the stream's rate (a
     * seek to the start is frame 0 again, as in the video). */
    p->renumber = false;
    if (GST_BUFFER_PTS_IS_VALID (buf) && p->segment.format == GST_FORMAT_TIME &&
        GST_VIDEO_INFO_FPS_N (&p->info) > 0) {
      const guint64 position =
          gst_segment_to_stream_time (&p->segment, GST_FORMAT_TIME, GST_BUFFER_PTS (buf));
      if (GST_CLOCK_TIME_IS_VALID (position)) {
        p->frame = (gint64)gst_util_uint64_scale_round (position, GST_VIDEO_INFO_FPS_N (&p->info),
            (guint64)GST_VIDEO_INFO_FPS_D (&p->info) * GST_SECOND);
        p->first_frame = p->frame;
        GST_DEBUG_OBJECT (self, "after the seek, frame %" G_GINT64_FORMAT, p->frame);
      }
    }
  }
  std::vector<locomotion::DecodedFrame> &decided = p->decided;
  try {
    const gint64 missing = loco_frames_missing (p->last_pts, GST_BUFFER_PTS (buf), &p->info);
    if (missing > 0) {
      const GstFlowReturn gap = gst_locomotion_decode_fill_gap (self, missing);
      if (gap != GST_FLOW_OK) {
        gst_buffer_unref (buf);
        return gap;
      }
    }
    gst_locomotion_decode_observe (self, buf);
    p->decoder->push (p->frame, p->observations, decided);
    p->last_pts = GST_BUFFER_PTS (buf);
    p->last_observations.assign (p->observations.begin (), p->observations.end ());
  } catch (const std::exception &e) {
    gst_buffer_unref (buf);
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Decoding failed: %s", e.what ()),
        ("Check the model, the camera and that motionflow comes before locomotiondecode; if "
         "they are sound, report this with the pipeline and GST_DEBUG=locomotiondecode:5."));
    return GST_FLOW_ERROR;
  }
  if (gst_debug_category_get_threshold (GST_CAT_DEFAULT) >= GST_LEVEL_TRACE)
    for (const locomotion::TrackObservation &o : p->observations)
      if (const locomotion::TemplateMatch *m = p->decoder->last_match (o.id)) {
        std::string ds;
        for (double d : m->distance)
          ds += " " + std::to_string (d).substr (0, 5);
        GST_TRACE_OBJECT (self,
            "frame %" G_GINT64_FORMAT " track %d: %d of %d samples valid, "
            "best template %d, D:%s",
            p->frame, o.id, m->valid_samples, m->samples, m->best (), ds.c_str ());
      }
  if (p->decoder->params ().keep_sequence)
    p->pts_of_frame.push_back (
        GST_BUFFER_PTS_IS_VALID (buf) ? (gint64)GST_BUFFER_PTS (buf) : (gint64)-1);
  GST_LOG_OBJECT (self, "frame %" G_GINT64_FORMAT ": %zu tracks, %zu frames decided", p->frame,
      p->observations.size (), decided.size ());
  p->frame++;
  p->held.push_back (GST_MINI_OBJECT_CAST (buf));
  try {
    return gst_locomotion_decode_release_all (self, decided);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, ("Decoding failed: %s", e.what ()),
        ("Check the model, the camera and that motionflow comes before locomotiondecode; if "
         "they are sound, report this with the pipeline and GST_DEBUG=locomotiondecode:5."));
    return GST_FLOW_ERROR;
  }
}

/* Drops the held frames (a flush); their sticky events are kept for the next buffer. */
static void
gst_locomotion_decode_flush_held (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  for (GstMiniObject *o : p->held) {
    if (GST_IS_EVENT (o)) {
      GstEvent *event = GST_EVENT (o);
      if (GST_EVENT_IS_STICKY (event) && GST_EVENT_TYPE (event) != GST_EVENT_SEGMENT &&
          GST_EVENT_TYPE (event) != GST_EVENT_EOS)
        gst_pad_store_sticky_event (self->srcpad, event);
    }
    gst_mini_object_unref (o);
  }
  p->held.clear ();
}

/* Whether an upstream camera event changes what the decoder projects with. */
static bool
gst_locomotion_decode_camera_changed (
    GstLocomotionDecodePrivate *p, const locomotion::Camera &camera, int fps_n, int fps_d)
{
  const locomotion::Camera *old = p->upstream_camera.get ();
  const bool rate_changed = (p->upstream_fps_n > 0) != (fps_n > 0) ||
                            (fps_n > 0 && gst_util_fraction_compare (p->upstream_fps_n,
                                              p->upstream_fps_d, fps_n, fps_d) != 0);
  return !old || rate_changed || old->image_size () != camera.image_size () ||
         old->camera_matrix () != camera.camera_matrix () ||
         old->distortion () != camera.distortion () || old->rvec () != camera.rvec () ||
         old->tvec () != camera.tvec ();
}

/* Decides what is held, writes the whole-sequence outputs, and forgets the decoder, before the
 * frame size, the rate or the camera change. */
static void
gst_locomotion_decode_restart (GstLocomotionDecode *self)
{
  GstLocomotionDecodePrivate *p = self->priv;
  gst_locomotion_decode_drain (self);
  gst_locomotion_decode_write_offline (self, false);
  p->decoder.reset ();
}

static gboolean
gst_locomotion_decode_sink_event (GstPad *pad, GstObject *parent, GstEvent *event)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (parent);
  GstLocomotionDecodePrivate *p = self->priv;

  switch (GST_EVENT_TYPE (event)) {
    case GST_EVENT_FLUSH_STOP:
      /* A flushing seek: the held frames are gone and nobody is where they were. */
      gst_locomotion_decode_flush_held (self);
      if (p->decoder)
        p->decoder->reset ();
      p->first_frame = p->frame;
      p->pts_of_frame.clear ();
      p->missing_frames.clear ();
      p->last_pts = GST_CLOCK_TIME_NONE;
      p->last_observations.clear ();
      p->last_mode.clear ();
      p->renumber = true;
      gst_segment_init (&p->segment, GST_FORMAT_TIME);
      return gst_pad_event_default (pad, parent, event);
    case GST_EVENT_SEGMENT:
      gst_event_copy_segment (event, &p->segment);
      /* Timestamps of another segment are not comparable: no gap is read across it. */
      p->last_pts = GST_CLOCK_TIME_NONE;
      break;
    case GST_EVENT_EOS: {
      const bool ok = gst_locomotion_decode_drain (self) != GST_FLOW_ERROR &&
                      gst_locomotion_decode_write_offline (self, true);
      if (!ok) {
        gst_event_unref (event);
        return FALSE;
      }
      return gst_pad_event_default (pad, parent, event);
    }
    case GST_EVENT_CAPS: {
      GstCaps *caps;
      gst_event_parse_caps (event, &caps);
      if (p->caps && gst_caps_is_equal (caps, p->caps))
        return gst_pad_event_default (pad, parent, event);
      GstVideoInfo info;
      if (!gst_video_info_from_caps (&info, caps)) {
        GST_WARNING_OBJECT (self, "not video caps: %" GST_PTR_FORMAT, caps);
        gst_event_unref (event);
        return FALSE;
      }
      /* Another format of frames of the same size and rate: decoding goes on, the caps keep
       * their place between the held frames (those before them leave under the old caps). */
      if (p->have_info && GST_VIDEO_INFO_WIDTH (&info) == GST_VIDEO_INFO_WIDTH (&p->info) &&
          GST_VIDEO_INFO_HEIGHT (&info) == GST_VIDEO_INFO_HEIGHT (&p->info) &&
          GST_VIDEO_INFO_FPS_N (&info) == GST_VIDEO_INFO_FPS_N (&p->info) &&
          GST_VIDEO_INFO_FPS_D (&info) == GST_VIDEO_INFO_FPS_D (&p->info)) {
        gst_caps_replace (&p->caps, caps);
        p->info = info;
        if (!p->held.empty ()) {
          p->held.push_back (GST_MINI_OBJECT_CAST (event));
          return TRUE;
        }
        return gst_pad_event_default (pad, parent, event);
      }
      /* New caps: the held frames leave under the old ones, then decoding restarts. */
      gst_locomotion_decode_restart (self);
      gst_caps_replace (&p->caps, caps);
      p->info = info;
      p->have_info = true;
      return gst_pad_event_default (pad, parent, event);
    }
    default:
      break;
  }

  std::unique_ptr<locomotion::Camera> camera;
  int fps_n = 0, fps_d = 1;
  if (loco_camera_event_parse (event, camera, fps_n, fps_d) &&
      gst_locomotion_decode_camera_changed (p, *camera, fps_n, fps_d)) {
    GST_OBJECT_LOCK (self);
    const bool overridden = !p->camera_path.empty () && p->fps_n > 0;
    GST_OBJECT_UNLOCK (self);
    GST_INFO_OBJECT (self, "camera and frame rate %d/%d from upstream", fps_n, fps_d);
    /* Only a change of what is in use restarts the tracks. */
    if (!overridden && p->decoder)
      gst_locomotion_decode_restart (self);
    p->upstream_camera = std::move (camera);
    p->upstream_fps_n = fps_n;
    p->upstream_fps_d = fps_d;
  }
  /* Other serialized events (segments, tags, ...) keep their place between the held frames. */
  if (GST_EVENT_IS_SERIALIZED (event) && !p->held.empty ()) {
    p->held.push_back (GST_MINI_OBJECT_CAST (event));
    return TRUE;
  }
  return gst_pad_event_default (pad, parent, event);
}

static gboolean
gst_locomotion_decode_sink_query (GstPad *pad, GstObject *parent, GstQuery *query)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (parent);
  GstLocomotionDecodePrivate *p = self->priv;

  switch (GST_QUERY_TYPE (query)) {
    case GST_QUERY_ALLOCATION: {
      if (!gst_pad_peer_query (self->srcpad, query))
        return FALSE;
      /* Up to latency + 1 buffers wait here: an upstream pool must hold that many more. */
      GST_OBJECT_LOCK (self);
      const guint requested = p->latency;
      GST_OBJECT_UNLOCK (self);
      const guint extra =
          gst_locomotion_decode_lag (requested, gst_locomotion_decode_fps (self)) + 1;
      for (guint i = 0; i < gst_query_get_n_allocation_pools (query); i++) {
        GstBufferPool *pool;
        guint size, min, max;
        gst_query_parse_nth_allocation_pool (query, i, &pool, &size, &min, &max);
        gst_query_set_nth_allocation_pool (
            query, i, pool, size, min + extra, max == 0 ? 0 : max + extra);
        if (pool)
          gst_object_unref (pool);
      }
      return TRUE;
    }
    case GST_QUERY_DRAIN:
      /* Everything held leaves before upstream reuses its buffers. */
      gst_locomotion_decode_drain (self);
      return gst_pad_query_default (pad, parent, query);
    default:
      return gst_pad_query_default (pad, parent, query);
  }
}

static gboolean
gst_locomotion_decode_src_query (GstPad *pad, GstObject *parent, GstQuery *query)
{
  GstLocomotionDecode *self = GST_LOCOMOTION_DECODE (parent);
  if (GST_QUERY_TYPE (query) != GST_QUERY_LATENCY)
    return gst_pad_query_default (pad, parent, query);

  if (!gst_pad_peer_query (self->sinkpad, query))
    return FALSE;
  gboolean live;
  GstClockTime min, max;
  gst_query_parse_latency (query, &live, &min, &max);
  GST_OBJECT_LOCK (self);
  const GstClockTime ours = self->priv->latency_time;
  GST_OBJECT_UNLOCK (self);
  min += ours;
  if (GST_CLOCK_TIME_IS_VALID (max))
    max += ours;
  GST_DEBUG_OBJECT (self, "latency %" GST_TIME_FORMAT " (ours %" GST_TIME_FORMAT ")",
      GST_TIME_ARGS (min), GST_TIME_ARGS (ours));
  gst_query_set_latency (query, live, min, max);
  return TRUE;
}
