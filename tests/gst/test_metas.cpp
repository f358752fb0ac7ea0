// SPDX-License-Identifier: LGPL-2.1-or-later
// The four metas through queue, tee, videoconvert and videoscale: kept, shared, rescaled right.
#include "loco_test_utils.hpp"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/check/gstharness.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <locomotion/states.hpp>

#include <cmath>
#include <cstring>
#include <string>

using namespace loco_test;

namespace
{

constexpr int kW = 160, kH = 120;

// A BGRx frame carrying one of each meta with known values.
GstBuffer *buffer_with_metas(GstBuffer **mask_out = nullptr, GstBuffer **flow_out = nullptr)
{
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGRx, kW, kH);
  info.fps_n = 10;
  GstBuffer *buf = buffer_from_bgr(make_background({kW, kH}), info, 0);

  // Mask at half resolution covering the whole frame.
  GstBuffer *mask = gst_buffer_new_allocate(nullptr, 80 * 60, nullptr);
  gst_buffer_memset(mask, 0, 0, 80 * 60);
  gst_buffer_memset(mask, 10 * 80, 255, 80);
  GstLocoMaskMeta *mm = gst_buffer_add_loco_mask_meta(buf, mask, 80, 60, 80, kW, kH);
  GstLocoBlob blob = {20, 20, 10, 30, 250, 25.0f, 35.0f};
  gst_loco_mask_meta_set_blobs(mm, &blob, 1);

  GstLocoTrack track{};
  track.tracking_id = 7;
  track.status = GST_LOCO_TRACK_CONFIRMED;
  track.x = 20;
  track.y = 20;
  track.w = 10;
  track.h = 30;
  track.foot_x = 25;
  track.foot_y = 50;
  track.head_x = 25;
  track.head_y = 20;
  track.ground_x = 1.5f;
  track.ground_y = 8.0f;
  track.height = 1.75f;
  track.speed = 1.3f;
  track.heading = 1.57f;
  gst_buffer_add_loco_track_meta(buf, &track, 1);

  GstBuffer *flow = gst_buffer_new_allocate(nullptr, gst_loco_flow_field_data_size(2, 2), nullptr);
  GstLocoFlowField field{};
  field.tracking_id = 7;
  field.x = 20;
  field.y = 20;
  field.step_x = field.step_y = 4;
  field.cols = field.rows = 2;
  field.vectors_offset = 0;
  field.valid_offset = 4 * 2 * sizeof(float);
  GstMapInfo map;
  gst_buffer_map(flow, &map, GST_MAP_WRITE);
  const float v[8] = {3, -2, 3, -2, 1, 0, 0, 0};
  memcpy(map.data, v, sizeof(v));
  const guint8 valid[4] = {1, 1, 1, 0};
  memcpy(map.data + field.valid_offset, valid, 4);
  gst_buffer_unmap(flow, &map);
  gst_buffer_add_loco_flow_meta(buf, &field, 1, flow);

  GstLocoState state{};
  state.tracking_id = 7;
  state.mode = GST_LOCO_MODE_WALK;
  state.phase = 9;
  state.state = 9;
  state.phi = 0.59f;
  state.confidence = 0.87f;
  for (int j = 0; j < GST_LOCO_N_JOINTS; ++j) {
    state.joints3d[j][0] = 1.5f;
    state.joints3d[j][1] = 8.0f;
    state.joints3d[j][2] = 0.1f * j;
    state.joints2d[j][0] = 25.0f + j;
    state.joints2d[j][1] = 50.0f - j;
  }
  gst_buffer_add_loco_state_meta(buf, &state, 1);

  if (mask_out)
    *mask_out = mask;
  else
    gst_buffer_unref(mask);
  if (flow_out)
    *flow_out = flow;
  else
    gst_buffer_unref(flow);
  return buf;
}

// Asserts every meta is on buf with its coordinates multiplied by (sx, sy); the mask and flow
// payloads are the very buffers given when not null.
void expect_metas(GstBuffer *buf, double sx, double sy, GstBuffer *mask = nullptr,
                  GstBuffer *flow = nullptr)
{
  GstLocoMaskMeta *mm = gst_buffer_get_loco_mask_meta(buf);
  ASSERT_NE(mm, nullptr);
  if (mask) {
    EXPECT_EQ(mm->mask, mask) << "the mask is shared, not copied";
  }
  EXPECT_EQ(mm->mask_width, 80u);
  EXPECT_EQ(mm->frame_width, guint(kW * sx + 0.5));
  EXPECT_EQ(mm->frame_height, guint(kH * sy + 0.5));
  ASSERT_EQ(mm->n_blobs, 1u);
  EXPECT_EQ(mm->blobs[0].x, int(20 * sx + 0.5));
  EXPECT_EQ(mm->blobs[0].height, int(30 * sy + 0.5));
  EXPECT_NEAR(mm->blobs[0].cx, 25 * sx, 1e-4);
  GstMapInfo map;
  ASSERT_TRUE(gst_buffer_map(mm->mask, &map, GST_MAP_READ));
  // Row 10 of the half-size mask is foreground: frame rows 20, 21 (times sy).
  EXPECT_EQ(gst_loco_mask_meta_value_at(mm, map.data, int(5 * sx), int(20 * sy)), 255);
  EXPECT_EQ(gst_loco_mask_meta_value_at(mm, map.data, int(5 * sx), int(40 * sy)), 0);
  EXPECT_EQ(gst_loco_mask_meta_value_at(mm, map.data, -1, 0), 0);
  gst_buffer_unmap(mm->mask, &map);
  // The scale is mask pixels per frame pixel: 80 / 160 = 0.5 before scaling, 0.5 / sx after.
  gdouble scale_x = 0, scale_y = 0;
  EXPECT_TRUE(gst_loco_mask_meta_get_scale(mm, &scale_x, &scale_y));
  EXPECT_NEAR(scale_x, 80.0 / guint(kW * sx + 0.5), 1e-9);
  EXPECT_NEAR(scale_y, 60.0 / guint(kH * sy + 0.5), 1e-9);

  GstLocoTrackMeta *tm = gst_buffer_get_loco_track_meta(buf);
  ASSERT_NE(tm, nullptr);
  const GstLocoTrack *t = gst_loco_track_meta_find(tm, 7);
  ASSERT_NE(t, nullptr);
  EXPECT_NEAR(t->x, 20 * sx, 1e-4);
  EXPECT_NEAR(t->w, 10 * sx, 1e-4);
  EXPECT_NEAR(t->foot_y, 50 * sy, 1e-4);
  EXPECT_NEAR(t->head_y, 20 * sy, 1e-4);
  EXPECT_FLOAT_EQ(t->ground_x, 1.5f);
  EXPECT_FLOAT_EQ(t->height, 1.75f);
  EXPECT_EQ(t->status, GST_LOCO_TRACK_CONFIRMED);
  EXPECT_EQ(gst_loco_track_meta_find(tm, 8), nullptr);

  GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(buf);
  ASSERT_NE(fm, nullptr);
  if (flow) {
    EXPECT_EQ(fm->data, flow) << "the flow vectors are shared, not copied";
  }
  const GstLocoFlowField *f = gst_loco_flow_meta_find(fm, 7);
  ASSERT_NE(f, nullptr);
  EXPECT_NEAR(f->x, 20 * sx, 1e-4);
  EXPECT_NEAR(f->step_y, 4 * sy, 1e-4);
  float dx, dy;
  gboolean valid = FALSE;
  EXPECT_TRUE(gst_loco_flow_meta_get_vector(fm, 0, 1, 0, &dx, &dy, &valid));
  EXPECT_TRUE(valid);
  EXPECT_NEAR(dx, 3 * sx, 1e-4);
  EXPECT_NEAR(dy, -2 * sy, 1e-4);
  EXPECT_TRUE(gst_loco_flow_meta_get_vector(fm, 0, 1, 1, &dx, &dy, &valid));
  EXPECT_FALSE(valid) << "sample (1, 1) was not measured";

  GstLocoStateMeta *sm = gst_buffer_get_loco_state_meta(buf);
  ASSERT_NE(sm, nullptr);
  const GstLocoState *s = gst_loco_state_meta_find(sm, 7);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->mode, GST_LOCO_MODE_WALK);
  EXPECT_EQ(s->phase, 9u);
  EXPECT_FLOAT_EQ(s->confidence, 0.87f);
  EXPECT_NEAR(s->joints2d[GST_LOCO_JOINT_LEFT_KNEE][0], (25 + GST_LOCO_JOINT_LEFT_KNEE) * sx, 1e-3);
  EXPECT_NEAR(s->joints2d[GST_LOCO_JOINT_LEFT_KNEE][1], (50 - GST_LOCO_JOINT_LEFT_KNEE) * sy, 1e-3);
  EXPECT_FLOAT_EQ(s->joints3d[GST_LOCO_JOINT_HEAD][2], 0.1f * GST_LOCO_JOINT_HEAD);
}

GstBuffer *through(const std::string &launch, const std::string &in_caps)
{
  GstHarness *h = gst_harness_new_parse(launch.c_str());
  gst_harness_set_src_caps_str(h, in_caps.c_str());
  GstBuffer *out = gst_harness_push_and_pull(h, buffer_with_metas());
  gst_harness_teardown(h);
  return out;
}

} // namespace

TEST(Metas, SurviveQueueSharingPayloads)
{
  GstHarness *h = gst_harness_new_parse("queue");
  gst_harness_set_src_caps_str(h, caps_string("BGRx", kW, kH).c_str());
  GstBuffer *mask, *flow;
  GstBuffer *out = gst_harness_push_and_pull(h, buffer_with_metas(&mask, &flow));
  ASSERT_NE(out, nullptr);
  expect_metas(out, 1, 1, mask, flow);
  gst_buffer_unref(out);
  gst_buffer_unref(mask);
  gst_buffer_unref(flow);
  gst_harness_teardown(h);
}

TEST(Metas, SurviveACopy)
{
  GstBuffer *mask, *flow;
  GstBuffer *in = buffer_with_metas(&mask, &flow);
  GstBuffer *copy = gst_buffer_copy_deep(in);
  gst_buffer_unref(in);
  expect_metas(copy, 1, 1, mask, flow);
  gst_buffer_unref(copy);
  gst_buffer_unref(mask);
  gst_buffer_unref(flow);
}

TEST(Metas, SurviveBothBranchesOfATee)
{
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch("appsrc name=src format=time ! tee name=t "
                                      "t. ! queue ! appsink name=a sync=false t. ! queue ! "
                                      "videoconvert ! appsink name=b sync=false",
                                      &err);
  ASSERT_EQ(err, nullptr);
  GstElement *src = gst_bin_get_by_name(GST_BIN(pipe), "src");
  GstCaps *caps = gst_caps_from_string(caps_string("BGRx", kW, kH).c_str());
  g_object_set(src, "caps", caps, nullptr);
  gst_caps_unref(caps);
  ASSERT_NE(gst_element_set_state(pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  GstBuffer *mask, *flow;
  ASSERT_EQ(gst_app_src_push_buffer(GST_APP_SRC(src), buffer_with_metas(&mask, &flow)),
            GST_FLOW_OK);
  gst_app_src_end_of_stream(GST_APP_SRC(src));
  for (const char *name : {"a", "b"}) {
    GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), name);
    GstSample *sample = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 5 * GST_SECOND);
    ASSERT_NE(sample, nullptr) << "branch " << name;
    expect_metas(gst_sample_get_buffer(sample), 1, 1, mask, flow);
    gst_sample_unref(sample);
    gst_object_unref(sink);
  }
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(src);
  gst_object_unref(pipe);
  gst_buffer_unref(mask);
  gst_buffer_unref(flow);
}

TEST(Metas, SurviveVideoconvert)
{
  GstBuffer *out = through("videoconvert ! capsfilter caps=video/x-raw,format=I420",
                           caps_string("BGRx", kW, kH));
  ASSERT_NE(out, nullptr);
  expect_metas(out, 1, 1);
  gst_buffer_unref(out);
}

TEST(Metas, AreRescaledByVideoscale)
{
  GstBuffer *out = through("videoscale ! capsfilter caps=video/x-raw,width=320,height=180",
                           caps_string("BGRx", kW, kH));
  ASSERT_NE(out, nullptr);
  expect_metas(out, 2.0, 1.5);
  gst_buffer_unref(out);
}

TEST(Metas, AreRescaledByVideoscaleDownToo)
{
  GstBuffer *out = through(
      "videoconvert ! videoscale ! capsfilter caps=video/x-raw,format=NV12,width=80,height=60",
      caps_string("BGRx", kW, kH));
  ASSERT_NE(out, nullptr);
  expect_metas(out, 0.5, 0.5);
  gst_buffer_unref(out);
}

// The flow accessor reads each sample of the 2x2 field of buffer_with_metas, in row-major order
// ((3, -2), (3, -2), (1, 0), unmeasured), and nothing outside the field or its data.
TEST(Metas, FlowVectorAccessorChecksEveryIndexAgainstTheData)
{
  GstBuffer *buf = buffer_with_metas();
  GstLocoFlowMeta *fm = gst_buffer_get_loco_flow_meta(buf);
  ASSERT_NE(fm, nullptr);
  const float want[4][2] = {{3, -2}, {3, -2}, {1, 0}, {0, 0}};
  GstMapInfo map;
  ASSERT_TRUE(gst_buffer_map(fm->data, &map, GST_MAP_READ));
  for (guint r = 0; r < 2; ++r)
    for (guint c = 0; c < 2; ++c) {
      SCOPED_TRACE("sample (" + std::to_string(c) + ", " + std::to_string(r) + ")");
      float dx = NAN, dy = NAN, mdx = NAN, mdy = NAN;
      gboolean valid = 2, mvalid = 2;
      ASSERT_TRUE(gst_loco_flow_meta_get_vector(fm, 0, c, r, &dx, &dy, &valid));
      ASSERT_TRUE(gst_loco_flow_meta_get_vector_mapped(fm, &map, 0, c, r, &mdx, &mdy, &mvalid));
      EXPECT_FLOAT_EQ(dx, want[r * 2 + c][0]);
      EXPECT_FLOAT_EQ(dy, want[r * 2 + c][1]);
      EXPECT_EQ(valid, r * 2 + c < 3 ? TRUE : FALSE);
      EXPECT_EQ(mdx, dx);
      EXPECT_EQ(mdy, dy);
      EXPECT_EQ(mvalid, valid);
    }
  // Out of range: FALSE, the outputs untouched.
  float dx = 42, dy = 42;
  gboolean valid = 2;
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 0, 2, 0, &dx, &dy, &valid)) << "col = cols";
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 0, 0, 2, &dx, &dy, &valid)) << "row = rows";
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 1, 0, 0, &dx, &dy, &valid)) << "index = n";
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, G_MAXUINT, 0, 0, &dx, &dy, &valid));
  EXPECT_FALSE(gst_loco_flow_meta_get_vector_mapped(fm, &map, 0, 0, G_MAXUINT, &dx, &dy, &valid));
  EXPECT_EQ(dx, 42);
  EXPECT_EQ(dy, 42);
  EXPECT_EQ(valid, 2);
  // Every output is optional.
  EXPECT_TRUE(gst_loco_flow_meta_get_vector(fm, 0, 1, 1, nullptr, nullptr, nullptr));

  // A field that says more than its data holds (a meta rewritten by hand, or from elsewhere):
  // in-range indices still read nothing beyond the data.
  GstLocoFlowField &f = fm->fields[0];
  f.rows = 3; // 6 samples over data for 4
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 0, 0, 0, &dx, &dy, &valid));
  f.rows = 2;
  f.valid_offset = map.size - 3; // validity running one byte past the end
  EXPECT_FALSE(gst_loco_flow_meta_get_vector_mapped(fm, &map, 0, 0, 0, &dx, &dy, &valid));
  f.valid_offset = G_MAXSIZE - 1; // an offset that would wrap a sum around
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 0, 0, 0, &dx, &dy, &valid));
  f.valid_offset = 4 * 2 * sizeof(float);
  f.vectors_offset = map.size - 4 * 2 * sizeof(float) + 1;
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 0, 0, 0, &dx, &dy, &valid));
  f.vectors_offset = 0;
  f.cols = G_MAXUINT; // cols × rows overflowing
  f.rows = G_MAXUINT;
  EXPECT_FALSE(gst_loco_flow_meta_get_vector(fm, 0, 0, 0, &dx, &dy, &valid));
  EXPECT_EQ(dx, 42);
  f.cols = f.rows = 2;
  EXPECT_TRUE(gst_loco_flow_meta_get_vector(fm, 0, 0, 0, &dx, &dy, &valid)) << "restored";
  gst_buffer_unmap(fm->data, &map);

  // The field itself for bindings, a copy.
  GstLocoFlowField *copy = gst_loco_flow_meta_get_field(fm, 0);
  ASSERT_NE(copy, nullptr);
  EXPECT_NE(copy, &fm->fields[0]);
  EXPECT_EQ(copy->tracking_id, 7u);
  EXPECT_EQ(copy->cols, 2u);
  gst_loco_flow_field_free(copy);
  EXPECT_EQ(gst_loco_flow_meta_get_field(fm, 1), nullptr);
  EXPECT_EQ((gst_buffer_get_loco_flow_meta)(buf), fm) << "the function for bindings";
  gst_buffer_unref(buf);
}

// The C API's modes are the core's table: each row of locomotion::kModes by its number and name.
TEST(Metas, ModesAreTheCoresTable)
{
  for (const locomotion::ModeInfo &m : locomotion::kModes)
    EXPECT_STREQ(gst_loco_mode_get_name(GstLocoMode(m.mode)), m.name);
  EXPECT_EQ(gst_loco_mode_get_name(GstLocoMode(locomotion::kModeCount)), nullptr);
}

TEST(Metas, SkeletonNamesAndPairs)
{
  EXPECT_STREQ(gst_loco_joint_get_name(GST_LOCO_JOINT_LEFT_KNEE), "left-knee");
  EXPECT_EQ(gst_loco_joint_get_name(GST_LOCO_N_JOINTS), nullptr);
  EXPECT_STREQ(gst_loco_mode_get_name(GST_LOCO_MODE_STAND), "stand");
  guint n = 0;
  const GstLocoJoint(*pairs)[2] = gst_loco_skeleton_get_pairs(&n);
  // A tree over all joints: one bone fewer than joints, every joint reached.
  EXPECT_EQ(n, guint(GST_LOCO_N_JOINTS - 1));
  bool seen[GST_LOCO_N_JOINTS] = {};
  seen[GST_LOCO_JOINT_HIPS] = true;
  for (guint i = 0; i < n; ++i) {
    EXPECT_TRUE(seen[pairs[i][0]]) << "parent listed before its child";
    seen[pairs[i][1]] = true;
  }
  for (bool s : seen)
    EXPECT_TRUE(s);
}
