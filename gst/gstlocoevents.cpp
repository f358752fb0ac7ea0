/* gst-locomotion: the upstream event by which humantrack tells bgsub where people stand.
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
