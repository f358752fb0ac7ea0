/* gst-locomotion: the custom events between the elements.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlocoevents.h"

GstEvent *
loco_hold_regions_event_new (
    const std::vector<cv::Rect> &regions, int frame_width, int frame_height)
{
  GValue list = G_VALUE_INIT;
  gst_value_array_init (&list, regions.size () * 4);
  for (const cv::Rect &r : regions)
    for (int v : { r.x, r.y, r.width, r.height }) {
      GValue iv = G_VALUE_INIT;
      g_value_init (&iv, G_TYPE_INT);
      g_value_set_int (&iv, v);
      gst_value_array_append_and_take_value (&list, &iv);
    }
  GstStructure *s = gst_structure_new (LOCO_HOLD_REGIONS_EVENT, "frame-width", G_TYPE_INT,
      frame_width, "frame-height", G_TYPE_INT, frame_height, NULL);
  gst_structure_take_value (s, "rects", &list);
  return gst_event_new_custom (GST_EVENT_CUSTOM_UPSTREAM, s);
}

gboolean
loco_hold_regions_event_parse (
    GstEvent *event, std::vector<cv::Rect> &regions, int &frame_width, int &frame_height)
{
  if (GST_EVENT_TYPE (event) != GST_EVENT_CUSTOM_UPSTREAM)
    return FALSE;
  const GstStructure *s = gst_event_get_structure (event);
  if (!s || !gst_structure_has_name (s, LOCO_HOLD_REGIONS_EVENT))
    return FALSE;
  const GValue *list = gst_structure_get_value (s, "rects");
  if (!list || !GST_VALUE_HOLDS_ARRAY (list) ||
      !gst_structure_get_int (s, "frame-width", &frame_width) ||
      !gst_structure_get_int (s, "frame-height", &frame_height))
    return FALSE;
  const guint n = gst_value_array_get_size (list) / 4;
  regions.clear ();
  for (guint i = 0; i < n; i++) {
    int v[4];
    for (guint k = 0; k < 4; k++)
      v[k] = g_value_get_int (gst_value_array_get_value (list, i * 4 + k));
    regions.emplace_back (v[0], v[1], v[2], v[3]);
  }
  return TRUE;
}

static void
loco_set_doubles (GstStructure *s, const char *field, const double *v, size_t n)
{
  GValue list = G_VALUE_INIT;
  gst_value_array_init (&list, n);
  for (size_t i = 0; i < n; i++) {
    GValue dv = G_VALUE_INIT;
    g_value_init (&dv, G_TYPE_DOUBLE);
    g_value_set_double (&dv, v[i]);
    gst_value_array_append_and_take_value (&list, &dv);
  }
  gst_structure_take_value (s, field, &list);
}

static bool
loco_get_doubles (const GstStructure *s, const char *field, std::vector<double> &out)
{
  const GValue *list = gst_structure_get_value (s, field);
  if (!list || !GST_VALUE_HOLDS_ARRAY (list))
    return false;
  out.clear ();
  for (guint i = 0; i < gst_value_array_get_size (list); i++) {
    const GValue *v = gst_value_array_get_value (list, i);
    if (!G_VALUE_HOLDS_DOUBLE (v))
      return false;
    out.push_back (g_value_get_double (v));
  }
  return true;
}

GstEvent *
loco_camera_event_new (const locomotion::Camera &camera, int fps_n, int fps_d)
{
  GstStructure *s = gst_structure_new (LOCO_CAMERA_EVENT, "image-width", G_TYPE_INT,
      camera.image_size ().width, "image-height", G_TYPE_INT, camera.image_size ().height,
      "framerate", GST_TYPE_FRACTION, fps_n, fps_n > 0 ? fps_d : 1, NULL);
  loco_set_doubles (s, "camera-matrix", camera.camera_matrix ().val, 9);
  loco_set_doubles (s, "distortion", camera.distortion ().data (), camera.distortion ().size ());
  loco_set_doubles (s, "rvec", camera.rvec ().val, 3);
  loco_set_doubles (s, "tvec", camera.tvec ().val, 3);
  return gst_event_new_custom (GST_EVENT_CUSTOM_DOWNSTREAM_STICKY, s);
}

gboolean
loco_camera_event_parse (
    GstEvent *event, std::unique_ptr<locomotion::Camera> &camera, int &fps_n, int &fps_d)
{
  if (GST_EVENT_TYPE (event) != GST_EVENT_CUSTOM_DOWNSTREAM_STICKY)
    return FALSE;
  const GstStructure *s = gst_event_get_structure (event);
  if (!s || !gst_structure_has_name (s, LOCO_CAMERA_EVENT))
    return FALSE;
  int w, h;
  std::vector<double> k, dist, rvec, tvec;
  if (!gst_structure_get_int (s, "image-width", &w) ||
      !gst_structure_get_int (s, "image-height", &h) ||
      !gst_structure_get_fraction (s, "framerate", &fps_n, &fps_d) ||
      !loco_get_doubles (s, "camera-matrix", k) || k.size () != 9 ||
      !loco_get_doubles (s, "distortion", dist) || !loco_get_doubles (s, "rvec", rvec) ||
      rvec.size () != 3 || !loco_get_doubles (s, "tvec", tvec) || tvec.size () != 3 || w <= 0 ||
      h <= 0 || fps_n < 0 || fps_d <= 0)
    return FALSE;
  try {
    camera = std::make_unique<locomotion::Camera> (cv::Size (w, h), cv::Matx33d (k.data ()), dist,
        cv::Vec3d (rvec.data ()), cv::Vec3d (tvec.data ()));
  } catch (const std::exception &) {
    return FALSE;
  }
  return TRUE;
}

GstEvent *
loco_person_heights_event_new (const std::vector<double> &heights)
{
  GstStructure *s = gst_structure_new_empty (LOCO_PERSON_HEIGHTS_EVENT);
  loco_set_doubles (s, "heights", heights.data (), heights.size ());
  return gst_event_new_custom (GST_EVENT_CUSTOM_UPSTREAM, s);
}

gboolean
loco_person_heights_event_parse (GstEvent *event, std::vector<double> &heights)
{
  if (GST_EVENT_TYPE (event) != GST_EVENT_CUSTOM_UPSTREAM)
    return FALSE;
  const GstStructure *s = gst_event_get_structure (event);
  if (!s || !gst_structure_has_name (s, LOCO_PERSON_HEIGHTS_EVENT))
    return FALSE;
  return loco_get_doubles (s, "heights", heights) ? TRUE : FALSE;
}
