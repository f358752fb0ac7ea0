// locomotiondecode in a GstHarness: fixed-lag holding, the latency query, EOS and flush, outputs
// and their errors, and what it does without upstream metas.
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <locomotion/synth_truth.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{

const int kWidth = 320, kHeight = 240;
const char *kCaps = "video/x-raw,format=GRAY8,width=320,height=240,framerate=25/1";

std::string source_file(const std::string &rel)
{
  const char *s = std::getenv("LOCOMOTION_SOURCE_DIR");
  return std::string(s ? s : ".") + "/" + rel;
}

fs::path temp_dir(const std::string &name)
{
  const char *b = std::getenv("LOCOMOTION_BUILD_DIR");
  fs::path dir =
      (b ? fs::path(b) : fs::temp_directory_path()) / "tests" / "locomotiondecode" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A frame i of one person walking along +X at 1.4 m/s, 8 m in front of the default camera.
GstBuffer *frame(int i, bool with_track = true)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, kWidth * kHeight, nullptr);
  gst_buffer_memset(buf, 0, 90, kWidth * kHeight);
  GST_BUFFER_PTS(buf) = gst_util_uint64_scale(i, GST_SECOND, 25);
  GST_BUFFER_DURATION(buf) = GST_SECOND / 25;
  if (with_track) {
    GstLocoTrack t{};
    t.tracking_id = 7;
    t.status = GST_LOCO_TRACK_CONFIRMED;
    t.x = 100 + i;
    t.y = 60;
    t.w = 30;
    t.h = 90;
    t.foot_x = t.x + 15;
    t.foot_y = 150;
    t.head_x = t.foot_x;
    t.head_y = 60;
    t.ground_x = -1.0f + 1.4f * i / 25;
    t.ground_y = 8;
    t.height = 1.75f;
    t.vx = 1.4f;
    t.speed = 1.4f;
    t.heading = 0;
    t.confidence = 1;
    gst_buffer_add_loco_track_meta(buf, &t, 1);
  }
  return buf;
}

struct Harness {
  GstHarness *h;
  GstBus *bus;
  explicit Harness(const std::string &props)
  {
    const std::string desc =
        "locomotiondecode camera=\"" + source_file("examples/cameras/default.yml") + "\" " + props;
    h = gst_harness_new_parse(desc.c_str());
    bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
  }
  ~Harness()
  {
    gst_harness_teardown(h);
    gst_object_unref(bus);
  }
  // Messages of a type posted so far, popped.
  int count(GstMessageType type)
  {
    int n = 0;
    while (GstMessage *m = gst_bus_pop_filtered(bus, type)) {
      ++n;
      gst_message_unref(m);
    }
    return n;
  }
};

} // namespace

// Each buffer waits `latency` frames; EOS releases the rest, every one with its state meta.
TEST(LocomotionDecode, HoldsLatencyFramesAndFlushesAtEos)
{
  Harness t("latency=5");
  gst_harness_set_src_caps_str(t.h, kCaps);
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(t.h), 0u) << "five frames held for five later ones";
  ASSERT_EQ(gst_harness_push(t.h, frame(5)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(t.h), 1u);
  for (int i = 6; i < 12; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(t.h), 7u);
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
  ASSERT_EQ(gst_harness_buffers_received(t.h), 12u) << "EOS lets every held frame out";
  for (int i = 0; i < 12; ++i) {
    GstBuffer *b = gst_harness_pull(t.h);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(GST_BUFFER_PTS(b), gst_util_uint64_scale(i, GST_SECOND, 25)) << "in order";
    const GstLocoStateMeta *m = gst_buffer_get_loco_state_meta(b);
    ASSERT_NE(m, nullptr) << "frame " << i;
    ASSERT_EQ(m->n_states, 1u);
    EXPECT_EQ(m->states[0].tracking_id, 7u);
    EXPECT_LE(m->states[0].state, 32u);
    EXPECT_GE(m->states[0].confidence, 0.0f);
    EXPECT_LE(m->states[0].confidence, 1.0f);
    // The pose stands where the track is: the feet near the ground point, the head up high.
    const float *ankle = m->states[0].joints3d[GST_LOCO_JOINT_LEFT_ANKLE];
    EXPECT_NEAR(ankle[1], 8.0, 0.5);
    EXPECT_GT(m->states[0].joints3d[GST_LOCO_JOINT_HEAD][2], 1.4);
    gst_buffer_unref(b);
  }
  // The EOS event follows the last frame.
  GstEvent *e;
  bool eos = false;
  while ((e = gst_harness_try_pull_event(t.h))) {
    eos |= GST_EVENT_TYPE(e) == GST_EVENT_EOS;
    gst_event_unref(e);
  }
  EXPECT_TRUE(eos);
}

// The latency query adds the held frames' duration; latency=0 holds nothing.
TEST(LocomotionDecode, AnswersTheLatencyQuery)
{
  Harness held("latency=10");
  gst_harness_set_src_caps_str(held.h, kCaps);
  ASSERT_EQ(gst_harness_push(held.h, frame(0)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_query_latency(held.h), 10 * GST_SECOND / 25);

  Harness none("latency=0");
  gst_harness_set_src_caps_str(none.h, kCaps);
  ASSERT_EQ(gst_harness_push(none.h, frame(0)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(none.h), 1u) << "the filtered estimate leaves at once";
  EXPECT_EQ(gst_harness_query_latency(none.h), 0u);
}

// A flushing seek drops the held frames and starts the decoding afresh.
TEST(LocomotionDecode, FlushDropsHeldFramesAndRestarts)
{
  Harness t("latency=4");
  gst_harness_set_src_caps_str(t.h, kCaps);
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_flush_stop(TRUE)));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_segment(&seg)));
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(100 + i)), GST_FLOW_OK);
  ASSERT_EQ(gst_harness_buffers_received(t.h), 1u) << "the old frames are gone; the lag refills";
  GstBuffer *b = gst_harness_pull(t.h);
  EXPECT_EQ(GST_BUFFER_PTS(b), gst_util_uint64_scale(100, GST_SECOND, 25));
  gst_buffer_unref(b);
}

// Frames without tracks pass (decided on nothing) with a single warning.
TEST(LocomotionDecode, WithoutTracksPassesFramesWithOneWarning)
{
  Harness t("latency=2");
  gst_harness_set_src_caps_str(t.h, kCaps);
  for (int i = 0; i < 20; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i, false)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
  EXPECT_EQ(gst_harness_buffers_received(t.h), 20u);
  EXPECT_EQ(t.count(GST_MESSAGE_WARNING), 1);
  EXPECT_EQ(t.count(GST_MESSAGE_ERROR), 0);
  GstBuffer *b = gst_harness_pull(t.h);
  const GstLocoStateMeta *m = gst_buffer_get_loco_state_meta(b);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->n_states, 0u);
  gst_buffer_unref(b);
}

// json-location: one line per frame, every frame, in order, readable back.
TEST(LocomotionDecode, WritesAJsonLinePerFrame)
{
  const fs::path dir = temp_dir("json");
  const std::string path = (dir / "out.jsonl").string();
  {
    Harness t("latency=3 json-location=\"" + path + "\"");
    gst_harness_set_src_caps_str(t.h, kCaps);
    for (int i = 0; i < 30; ++i)
      ASSERT_EQ(gst_harness_push(t.h, frame(i, i < 10 || i >= 15)), GST_FLOW_OK);
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
  }
  const std::vector<locomotion::TruthFrame> lines = locomotion::read_truth(path);
  ASSERT_EQ(lines.size(), 30u);
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(lines[size_t(i)].frame, i);
    ASSERT_TRUE(lines[size_t(i)].pts.has_value());
    EXPECT_EQ(*lines[size_t(i)].pts, std::int64_t(gst_util_uint64_scale(i, GST_SECOND, 25)));
    EXPECT_EQ(lines[size_t(i)].tracks.size(), (i < 10 || i >= 15) ? 1u : 0u) << "frame " << i;
  }
  EXPECT_EQ(lines[0].tracks[0].id, 7);
  EXPECT_NEAR(lines[0].tracks[0].ground.y(), 8.0, 1e-3);
}

// Outputs that cannot be written and models that cannot be read fail at start, clearly.
TEST(LocomotionDecode, BadFilesAreErrorsAtStart)
{
  for (const std::string props :
       {"json-location=/nonexistent-dir/out.jsonl",
        "offline-json-location=/nonexistent-dir/out.jsonl", "model=/nonexistent-dir/model.json"}) {
    GstElement *e = gst_parse_launch(("locomotiondecode " + props).c_str(), nullptr);
    ASSERT_NE(e, nullptr);
    GstBus *bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE) << props;
    GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    ASSERT_NE(m, nullptr) << props;
    GError *err = nullptr;
    gst_message_parse_error(m, &err, nullptr);
    EXPECT_NE(std::string(err->message).find("/nonexistent-dir/"), std::string::npos)
        << err->message;
    g_error_free(err);
    gst_message_unref(m);
    gst_element_set_state(e, GST_STATE_NULL);
    gst_object_unref(e);
    gst_object_unref(bus);
  }
}

// A serialized event pushed between frames leaves between the same frames, after the held ones.
TEST(LocomotionDecode, SerializedEventsKeepTheirPlaceBetweenHeldFrames)
{
  Harness t("latency=3");
  gst_harness_set_src_caps_str(t.h, kCaps);
  auto custom_events = [&] {
    int n = 0;
    while (GstEvent *e = gst_harness_try_pull_event(t.h)) {
      n += GST_EVENT_TYPE(e) == GST_EVENT_CUSTOM_DOWNSTREAM;
      gst_event_unref(e);
    }
    return n;
  };
  ASSERT_EQ(gst_harness_push(t.h, frame(0)), GST_FLOW_OK);
  ASSERT_EQ(gst_harness_push(t.h, frame(1)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(
      t.h, gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM, gst_structure_new_empty("marker"))));
  int seen = custom_events();
  for (int i = 2; i < 5; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(t.h), 2u);
  seen += custom_events();
  EXPECT_EQ(seen, 0) << "frames 0 and 1 have left; the marker waits before frame 2";
  ASSERT_EQ(gst_harness_push(t.h, frame(5)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(t.h), 3u);
  EXPECT_EQ(custom_events(), 1) << "the marker went out with frame 2";
}

// A track meta with NaN in it is left undecoded, with one warning; the stream goes on.
TEST(LocomotionDecode, MalformedTracksAreSkippedWithOneWarning)
{
  Harness t("latency=0");
  gst_harness_set_src_caps_str(t.h, kCaps);
  for (int i = 0; i < 5; ++i) {
    GstBuffer *b = frame(i);
    GstLocoTrackMeta *m = gst_buffer_get_loco_track_meta(b);
    m->tracks[0].ground_x = NAN;
    ASSERT_EQ(gst_harness_push(t.h, b), GST_FLOW_OK);
  }
  EXPECT_EQ(gst_harness_buffers_received(t.h), 5u);
  int malformed = 0;
  while (GstMessage *m = gst_bus_pop_filtered(t.bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gst_message_parse_warning(m, &err, nullptr);
    malformed += std::string(err->message).find("malformed track") != std::string::npos;
    g_error_free(err);
    gst_message_unref(m);
  }
  EXPECT_EQ(malformed, 1);
  EXPECT_EQ(t.count(GST_MESSAGE_ERROR), 0);
  GstBuffer *b = gst_harness_pull(t.h);
  EXPECT_EQ(gst_buffer_get_loco_state_meta(b)->n_states, 0u);
  gst_buffer_unref(b);
}
