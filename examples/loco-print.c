/* gst-locomotion example: run the whole chain and print each person's mode and gait phase,
 * read from the metas through the installed C API (pkg-config gstreamer-locomotion-1.0).
 *
 *   loco-print VIDEO CAMERA [FRAMERATE]
 *
 * e.g. loco-print /usr/share/doc/opencv-doc/examples/data/vtest.avi \
 *          examples/cameras/pets09-view001.yml 7/1
 *
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>

#include <stdio.h>

/* One line per person per frame: id, mode, phase, confidence, where they stand. */
static void
print_frame (guint64 frame, GstBuffer *buf)
{
  const GstLocoStateMeta *states = gst_buffer_get_loco_state_meta (buf);
  const GstLocoTrackMeta *tracks = gst_buffer_get_loco_track_meta (buf);
  guint i;

  if (!states)
    return;
  for (i = 0; i < states->n_states; i++) {
    const GstLocoState *s = &states->states[i];
    const GstLocoTrack *t = tracks ? gst_loco_track_meta_find (tracks, s->tracking_id) : NULL;
    printf ("frame %" G_GUINT64_FORMAT " track %u %s phase %u state %u confidence %.2f", frame,
        s->tracking_id, gst_loco_mode_get_name (s->mode), s->phase, s->state, s->confidence);
    if (t)
      printf (" at %.2f %.2f m, %.2f m/s", t->ground_x, t->ground_y, t->speed);
    printf ("\n");
  }
}

int
main (int argc, char **argv)
{
  GstElement *pipeline, *sink;
  GstSample *sample;
  GstBus *bus;
  GstMessage *msg;
  GError *error = NULL;
  gchar *desc;
  guint64 frame = 0;
  int status = 0;

  gst_init (&argc, &argv);
  if (argc < 3 || argc > 4) {
    fprintf (stderr, "usage: %s VIDEO CAMERA [FRAMERATE]\n", argv[0]);
    return 2;
  }
  desc = g_strdup_printf ("filesrc location=\"%s\" ! decodebin ! videoconvert ! bgsub ! "
                          "humantrack camera=\"%s\" framerate=%s ! motionflow ! "
                          "locomotiondecode ! appsink name=sink sync=false",
      argv[1], argv[2], argc == 4 ? argv[3] : "0/1");
  pipeline = gst_parse_launch (desc, &error);
  g_free (desc);
  if (!pipeline || error) {
    fprintf (stderr, "cannot build the pipeline: %s\n", error ? error->message : "unknown error");
    g_clear_error (&error);
    return 1;
  }
  sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  bus = gst_element_get_bus (pipeline);
  gst_element_set_state (pipeline, GST_STATE_PLAYING);

  /* Until the end of the stream, or an error: one that stops the pipeline before its first
   * frame (a missing model, a bad camera file) never brings EOS to the sink. */
  msg = NULL;
  while (!gst_app_sink_is_eos (GST_APP_SINK (sink))) {
    sample = gst_app_sink_try_pull_sample (GST_APP_SINK (sink), 100 * GST_MSECOND);
    if (sample) {
      print_frame (frame++, gst_sample_get_buffer (sample));
      gst_sample_unref (sample);
    } else if ((msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR))) {
      break;
    }
  }

  /* The stream ended or failed: say which. */
  if (!msg)
    msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
  if (msg) {
    gchar *debug = NULL;
    gst_message_parse_error (msg, &error, &debug);
    fprintf (stderr, "error: %s (%s)\n", error->message, debug ? debug : "");
    g_clear_error (&error);
    g_free (debug);
    gst_message_unref (msg);
    status = 1;
  }
  fprintf (stderr, "%" G_GUINT64_FORMAT " frames\n", frame);
  gst_object_unref (bus);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
  return status;
}
