/* gst-locomotion: the metas (gst-libs) to and from the core's types, in one place for every
 * element.
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#include "gstlococonvert.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

GstLocoBlob
loco_blob_to_meta (const locomotion::Blob &b, double sx, double sy)
{
  GstLocoBlob mb;
  mb.x = (gint)std::floor (b.box.x * sx);
  mb.y = (gint)std::floor (b.box.y * sy);
  mb.width = (gint)std::ceil (b.box.width * sx);
  mb.height = (gint)std::ceil (b.box.height * sy);
  mb.area = (guint)std::lround (b.area * sx * sy);
  /* Pixel centres scale about the pixel's middle, not its corner. */
  mb.cx = (gfloat)((b.centroid.x + 0.5) * sx - 0.5);
  mb.cy = (gfloat)((b.centroid.y + 0.5) * sy - 0.5);
  return mb;
}

locomotion::Blob
loco_blob_from_meta (const GstLocoBlob &b)
{
  locomotion::Blob lb;
  lb.box = cv::Rect (b.x, b.y, b.width, b.height);
  lb.area = (int)b.area;
  lb.centroid = cv::Point2d (b.cx, b.cy);
  return lb;
}

GstLocoTrack
loco_track_to_meta (const locomotion::Track &t, double sx, double sy)
{
  GstLocoTrack m{};
  m.tracking_id = (guint)t.id;
  m.status = t.status == locomotion::TrackStatus::Tentative   ? GST_LOCO_TRACK_TENTATIVE
             : t.status == locomotion::TrackStatus::Confirmed ? GST_LOCO_TRACK_CONFIRMED
                                                              : GST_LOCO_TRACK_LOST;
  m.first_seen = (GstClockTime)(t.first_seen * GST_SECOND);
  m.last_seen = (GstClockTime)(t.last_seen * GST_SECOND);
  m.x = (gfloat)(t.box.x * sx);
  m.y = (gfloat)(t.box.y * sy);
  m.w = (gfloat)(t.box.width * sx);
  m.h = (gfloat)(t.box.height * sy);
  m.foot_x = (gfloat)(t.foot_px.x * sx);
  m.foot_y = (gfloat)(t.foot_px.y * sy);
  m.head_x = (gfloat)(t.head_px.x * sx);
  m.head_y = (gfloat)(t.head_px.y * sy);
  m.ground_x = (gfloat)t.ground.x ();
  m.ground_y = (gfloat)t.ground.y ();
  m.height = (gfloat)t.height_m;
  m.vx = (gfloat)t.velocity.x ();
  m.vy = (gfloat)t.velocity.y ();
  m.speed = (gfloat)t.speed_mps;
  m.heading = (gfloat)t.heading;
  m.confidence = (gfloat)t.confidence;
  return m;
}

cv::Rect
loco_track_box (const GstLocoTrack &t)
{
  return cv::Rect (
      (int)std::floor (t.x), (int)std::floor (t.y), (int)std::ceil (t.w), (int)std::ceil (t.h));
}

bool
loco_track_is_decodable (const GstLocoTrack &t)
{
  return std::isfinite (t.ground_x) && std::isfinite (t.ground_y) && std::isfinite (t.vx) &&
         std::isfinite (t.vy) && std::isfinite (t.heading) && std::isfinite (t.speed) &&
         t.height > 0 && std::isfinite (t.height) && std::isfinite (t.x) && std::isfinite (t.y) &&
         std::isfinite (t.w) && std::isfinite (t.h);
}

locomotion::TrackObservation
loco_track_observation (const GstLocoTrack &t)
{
  locomotion::TrackObservation o;
  o.id = (int)t.tracking_id;
  o.bbox = cv::Rect ((int)std::lround (t.x), (int)std::lround (t.y), (int)std::lround (t.w),
      (int)std::lround (t.h));
  o.ground = Eigen::Vector2d (t.ground_x, t.ground_y);
  o.velocity = Eigen::Vector2d (t.vx, t.vy);
  o.height = t.height;
  o.speed = t.speed;
  o.heading = t.heading;
  o.lost = t.status == GST_LOCO_TRACK_LOST;
  /* The feet where the person was seen in this frame (the box's bottom centre), not where the
   * tracker's filter puts them: the templates are aligned on them. */
  o.foot_px = cv::Point2d (t.x + 0.5 * t.w, t.y + t.h);
  return o;
}

gsize
loco_flow_fields_data_size (const std::vector<locomotion::FlowField> &fields)
{
  gsize total = 0;
  for (const locomotion::FlowField &f : fields)
    total += gst_loco_flow_field_data_size ((guint)f.cols, (guint)f.rows);
  return total;
}

gsize
loco_flow_fields_to_meta (const std::vector<locomotion::FlowField> &fields,
    const std::vector<guint> &tracking_ids, guint8 *data, std::vector<GstLocoFlowField> &out)
{
  static_assert (sizeof (cv::Point2f) == 2 * sizeof (gfloat), "packed float pairs");
  out.clear ();
  gsize offset = 0;
  for (size_t i = 0; i < fields.size (); i++) {
    const locomotion::FlowField &f = fields[i];
    GstLocoFlowField mf;
    mf.tracking_id = tracking_ids[i];
    mf.x = (gfloat)f.region.x;
    mf.y = (gfloat)f.region.y;
    mf.step_x = mf.step_y = (gfloat)f.step;
    mf.cols = (guint)f.cols;
    mf.rows = (guint)f.rows;
    mf.vectors_offset = offset;
    mf.valid_offset = offset + f.vectors.size () * 2 * sizeof (gfloat);
    if (!f.vectors.empty ()) {
      memcpy (
          data + mf.vectors_offset, f.vectors.data (), f.vectors.size () * sizeof (cv::Point2f));
      memcpy (data + mf.valid_offset, f.valid.data (), f.valid.size ());
    }
    offset += gst_loco_flow_field_data_size (mf.cols, mf.rows);
    out.push_back (mf);
  }
  return offset;
}

/* Every sample of field `index` through the bounds-checked accessor, in pixels of this frame;
 * false when the field does not lie within its data. */
static bool
loco_flow_read_samples (const GstLocoFlowMeta *meta, const GstMapInfo &map, guint index,
    std::vector<cv::Point2f> &vectors, std::vector<std::uint8_t> &valid)
{
  const GstLocoFlowField &field = meta->fields[index];
  const size_t samples = (size_t)field.cols * field.rows;
  vectors.resize (samples);
  valid.resize (samples);
  for (guint r = 0; r < field.rows; r++)
    for (guint c = 0; c < field.cols; c++) {
      const size_t k = (size_t)r * field.cols + c;
      gboolean measured;
      if (!gst_loco_flow_meta_get_vector_mapped (
              meta, &map, index, c, r, &vectors[k].x, &vectors[k].y, &measured))
        return false;
      valid[k] = measured ? 1 : 0;
    }
  return true;
}

bool
loco_flow_field_from_meta (
    const GstLocoFlowMeta *meta, const GstMapInfo &map, guint index, locomotion::FlowField &f)
{
  if (index >= meta->n_fields)
    return false;
  const GstLocoFlowField &field = meta->fields[index];
  const gsize samples = (gsize)field.cols * field.rows;
  if (samples == 0 || samples > (1u << 22) || !(field.step_x > 0) || !std::isfinite (field.x) ||
      !std::isfinite (field.y))
    return false;
  f.step = std::max (1, (int)std::lround (field.step_x));
  f.cols = (int)field.cols;
  f.rows = (int)field.rows;
  f.region = cv::Rect (
      (int)std::lround (field.x), (int)std::lround (field.y), f.cols * f.step, f.rows * f.step);
  return loco_flow_read_samples (meta, map, index, f.vectors, f.valid);
}

bool
loco_flow_view_from_meta (const GstLocoFlowMeta *meta, const GstMapInfo &map, guint index,
    std::vector<cv::Point2f> &vectors, std::vector<std::uint8_t> &valid,
    locomotion::FlowGridView &view)
{
  if (index >= meta->n_fields || !loco_flow_read_samples (meta, map, index, vectors, valid))
    return false;
  const GstLocoFlowField &field = meta->fields[index];
  view.track_id = (int)field.tracking_id;
  view.origin = cv::Point2f (field.x, field.y);
  view.step = cv::Point2f (field.step_x, field.step_y);
  view.cols = (int)field.cols;
  view.rows = (int)field.rows;
  view.vectors = vectors.data ();
  view.valid = valid.data ();
  /* The accessor already gave pixels of this frame. */
  view.vector_scale = cv::Point2f (1, 1);
  return true;
}

GstLocoState
loco_state_to_meta (const locomotion::DecodedTrack &t)
{
  GstLocoState s{};
  s.tracking_id = (guint)t.track.id;
  s.mode = (GstLocoMode)t.mode;
  s.phase = (guint)t.phase;
  s.state = (guint)t.state;
  s.phi = (gfloat)t.phi;
  s.confidence = (gfloat)t.confidence;
  s.cadence = (gfloat)t.cadence;
  for (int j = 0; j < locomotion::kJointCount; j++) {
    for (int k = 0; k < 3; k++)
      s.joints3d[j][k] = (gfloat)t.joints3d.joints[(size_t)j][k];
    s.joints2d[j][0] = (gfloat)t.joints2d[(size_t)j].x;
    s.joints2d[j][1] = (gfloat)t.joints2d[(size_t)j].y;
  }
  return s;
}

/* The metas' C enum numbers the modes as the core's table. */
static_assert ((int)GST_LOCO_MODE_WALK == (int)locomotion::Mode::Walk &&
                   (int)GST_LOCO_MODE_RUN == (int)locomotion::Mode::Run &&
                   (int)GST_LOCO_MODE_STAND == (int)locomotion::Mode::Stand &&
                   locomotion::kModeCount == 3,
    "GstLocoMode (gst-libs/gst/locomotion/gstlocoskeleton.h) must list locomotion::kModes");

void
loco_state_to_overlay (const GstLocoState &s, locomotion::OverlayPerson &op)
{
  if ((guint)s.mode >= (guint)locomotion::kModeCount || s.state >= (guint)locomotion::kStates ||
      s.phase >= (guint)locomotion::kPhases)
    throw std::runtime_error ("the GstLocoStateMeta of track " + std::to_string (s.tracking_id) +
                              " has mode " + std::to_string ((int)s.mode) + ", state " +
                              std::to_string (s.state) + ", phase " + std::to_string (s.phase) +
                              ": expected mode 0-" + std::to_string (locomotion::kModeCount - 1) +
                              ", state 0-" + std::to_string (locomotion::kStates - 1) +
                              " and phase 0-" + std::to_string (locomotion::kPhases - 1) +
                              " (fix the element that attached it)");
  op.has_state = true;
  op.mode = (locomotion::Mode)s.mode;
  op.phase = (int)s.phase;
  op.state = (int)s.state;
  op.confidence = s.confidence;
  op.cadence = s.cadence;
  op.has_pose = true;
  static_assert ((int)GST_LOCO_N_JOINTS == locomotion::kJointCount, "one joint order");
  for (int j = 0; j < locomotion::kJointCount; j++) {
    op.joints2d[j] = cv::Point2f (s.joints2d[j][0], s.joints2d[j][1]);
    op.joints3d[j] = cv::Point3f (s.joints3d[j][0], s.joints3d[j][1], s.joints3d[j][2]);
  }
}
