// SPDX-License-Identifier: LGPL-2.1-or-later
// locomotiondecode in a GstHarness: fixed-lag holding, the latency query, EOS and flush, outputs
// and their errors, and what it does without upstream metas.
#include "loco_test_utils.hpp"
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <locomotion/synth_truth.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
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

// A frame i of one person walking along +X at 1.4 m/s, 8 m in front of the default camera
// (lost: the tracker only predicts where they are).
GstBuffer *frame(int i, bool with_track = true, bool lost = false)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, kWidth * kHeight, nullptr);
  gst_buffer_memset(buf, 0, 90, kWidth * kHeight);
  GST_BUFFER_PTS(buf) = gst_util_uint64_scale(i, GST_SECOND, 25);
  GST_BUFFER_DURATION(buf) = GST_SECOND / 25;
  if (with_track) {
    GstLocoTrack t = loco_test::walker_track(i);
    if (lost)
      t.status = GST_LOCO_TRACK_LOST;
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

// Frames where the tracker lost the person are not decoded as a person: no state, no JSON
// record; the frames themselves pass, and the person is decoded again when seen.
TEST(LocomotionDecode, LostTracksAreNotReported)
{
  const fs::path dir = temp_dir("lost");
  const std::string json = (dir / "out.jsonl").string();
  Harness t("latency=3 json-location=\"" + json + "\"");
  gst_harness_set_src_caps_str(t.h, kCaps);
  for (int i = 0; i < 30; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i, true, i >= 10 && i < 16)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
  ASSERT_EQ(gst_harness_buffers_received(t.h), 30u);
  for (int i = 0; i < 30; ++i) {
    GstBuffer *b = gst_harness_pull(t.h);
    const GstLocoStateMeta *m = gst_buffer_get_loco_state_meta(b);
    const guint states = m ? m->n_states : 0;
    EXPECT_EQ(states, i >= 10 && i < 16 ? 0u : 1u) << "frame " << i;
    gst_buffer_unref(b);
  }
  std::ifstream in(json);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    const int f = j["frame"].get<int>();
    EXPECT_EQ(j["tracks"].size(), f >= 10 && f < 16 ? 0u : 1u) << "frame " << f;
    ++lines;
  }
  EXPECT_EQ(lines, 30) << "a line for every frame, lost or not";
}

// The decoder's switches read back as set.
TEST(LocomotionDecode, SpeedWindowAndStandTemplateReadBack)
{
  for (const auto &[props, want_window, want_stand, want_weight] :
       {std::tuple{"speed-window=0.25 stand-template=false speed-weight=1", 0.25, false, 1.0},
        std::tuple{"", 0.6, true, 0.1}}) {
    Harness t(props);
    GstElement *e = gst_harness_find_element(t.h, "locomotiondecode");
    ASSERT_NE(e, nullptr);
    gdouble window = -1, weight = -1;
    gboolean stand = !want_stand;
    g_object_get(e, "speed-window", &window, "stand-template", &stand, "speed-weight", &weight,
                 NULL);
    EXPECT_DOUBLE_EQ(window, want_window) << props;
    EXPECT_EQ(bool(stand), want_stand) << props;
    EXPECT_DOUBLE_EQ(weight, want_weight) << props;
    gst_object_unref(e);
  }
}

// silhouette-weight (off by default), heading-search (20° by default) and heading-search-time
// (0.1 s) read back as set; with a weight the decoder reads bgsub's mask, and says once when
// there is none (the phase then comes from the flow).
TEST(LocomotionDecode, SilhouetteWeightReadsTheMaskOrWarnsOnce)
{
  for (const auto &[props, want, turn_wanted, time_wanted] :
       {std::tuple{"", 0.0, 20.0, 0.1},
        std::tuple{"silhouette-weight=1.5 heading-search=0", 1.5, 0.0, 0.1},
        std::tuple{"heading-search=35 heading-search-time=0", 0.0, 35.0, 0.0}}) {
    Harness t(props);
    GstElement *e = gst_harness_find_element(t.h, "locomotiondecode");
    ASSERT_NE(e, nullptr);
    gdouble weight = -1, turn = -1, time_s = -1;
    g_object_get(e, "silhouette-weight", &weight, "heading-search", &turn, "heading-search-time",
                 &time_s, NULL);
    EXPECT_DOUBLE_EQ(weight, want) << props;
    EXPECT_DOUBLE_EQ(turn, turn_wanted) << props;
    EXPECT_DOUBLE_EQ(time_s, time_wanted) << props;
    GParamSpec *spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "silhouette-weight");
    ASSERT_NE(spec, nullptr);
    EXPECT_NE(std::string(g_param_spec_get_blurb(spec)).find("line of sight"), std::string::npos);
    gst_object_unref(e);
  }
  for (const bool with_mask : {false, true}) {
    Harness t("latency=2 silhouette-weight=1");
    gst_harness_set_src_caps_str(t.h, kCaps);
    for (int i = 0; i < 10; ++i) {
      GstBuffer *buf = frame(i);
      if (with_mask) {
        GstBuffer *mask = gst_buffer_new_allocate(nullptr, kWidth * kHeight, nullptr);
        gst_buffer_memset(mask, 0, GST_LOCO_MASK_BACKGROUND, kWidth * kHeight);
        gst_buffer_add_loco_mask_meta(buf, mask, kWidth, kHeight, kWidth, kWidth, kHeight);
        gst_buffer_unref(mask);
      }
      ASSERT_EQ(gst_harness_push(t.h, buf), GST_FLOW_OK);
    }
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
    EXPECT_EQ(gst_harness_buffers_received(t.h), 10u);
    // The frames carry no flow (one warning for that); without a mask, one more.
    EXPECT_EQ(t.count(GST_MESSAGE_WARNING), with_mask ? 1 : 2) << "mask " << with_mask;
    EXPECT_EQ(t.count(GST_MESSAGE_ERROR), 0);
    GstBuffer *b = gst_harness_pull(t.h);
    const GstLocoStateMeta *m = gst_buffer_get_loco_state_meta(b);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->n_states, 1u);
    gst_buffer_unref(b);
  }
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
        "offline-json-location=/nonexistent-dir/out.jsonl", "model=/nonexistent-dir/model.json",
        // Written at EOS, but its folder is checked at start (issue 17: it failed at EOS, after
        // the whole stream had been processed).
        "bvh-location=/nonexistent-dir/track-%u.bvh"}) {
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

namespace
{

// The message text and details of the first message of a type on the bus ("" when none).
std::string first_message(GstBus *bus, GstMessageType type)
{
  GstMessage *m = gst_bus_pop_filtered(bus, type);
  if (!m)
    return "";
  GError *err = nullptr;
  gchar *dbg = nullptr;
  if (type == GST_MESSAGE_ERROR)
    gst_message_parse_error(m, &err, &dbg);
  else
    gst_message_parse_warning(m, &err, &dbg);
  std::string text = std::string(err->message) + " | " + (dbg ? dbg : "");
  g_error_free(err);
  g_free(dbg);
  gst_message_unref(m);
  return text;
}

// Warnings posted so far whose text holds `what`, popped (with every other message).
int warnings_about(GstBus *bus, const std::string &what)
{
  int n = 0;
  while (GstMessage *m = gst_bus_pop(bus)) {
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
      GError *err = nullptr;
      gst_message_parse_warning(m, &err, nullptr);
      n += std::string(err->message).find(what) != std::string::npos;
      g_error_free(err);
    }
    gst_message_unref(m);
  }
  return n;
}

// A flushing seek as upstream does it: flush, then a segment from `start`.
void seek(GstHarness *h, GstClockTime start)
{
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  seg.start = seg.time = seg.position = start;
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_segment(&seg)));
}

} // namespace

// Issue 17: latency=10000 held up to 10000 whole frames (1.13 GB on vtest.avi). At most 3 s of
// the capture rate are held (75 frames at 25 fps), with a warning that says so; the latency
// query and the frames that leave agree.
TEST(LocomotionDecode, LatencyIsCappedAtAFewSecondsWithAWarning)
{
  Harness t("latency=10000");
  gst_harness_set_src_caps_str(t.h, kCaps);
  for (int i = 0; i < 100; ++i)
    ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(t.h), 25u) << "75 frames held, not 10000";
  EXPECT_EQ(gst_harness_query_latency(t.h), 75 * GST_SECOND / 25);
  EXPECT_EQ(warnings_about(t.bus, "holds 75 frames, not latency=10000"), 1) << "said once";
  ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
  EXPECT_EQ(gst_harness_buffers_received(t.h), 100u);

  // The default and anything within the cap are held as asked, without a word.
  Harness ok("latency=60");
  gst_harness_set_src_caps_str(ok.h, kCaps);
  for (int i = 0; i < 70; ++i)
    ASSERT_EQ(gst_harness_push(ok.h, frame(i)), GST_FLOW_OK);
  EXPECT_EQ(gst_harness_buffers_received(ok.h), 10u);
  EXPECT_EQ(warnings_about(ok.bus, "holds"), 0);
}

// Issue 17: after a flushing seek the JSON frame counter went on counting (the file said frame
// 160 at pts 0). Frame numbers follow the stream position: a seek to the start is frame 0 again,
// a seek to 4 s at 25 fps is frame 100; the offline file agrees.
TEST(LocomotionDecode, FrameNumbersFollowTheStreamPositionAfterASeek)
{
  const fs::path dir = temp_dir("seek");
  const std::string json = (dir / "out.jsonl").string(), offline = (dir / "off.jsonl").string();
  {
    Harness t("latency=0 json-location=\"" + json + "\" offline-json-location=\"" + offline + "\"");
    gst_harness_set_src_caps_str(t.h, kCaps);
    for (int i = 0; i < 10; ++i)
      ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
    seek(t.h, 0);
    for (int i = 0; i < 10; ++i)
      ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
    seek(t.h, 4 * GST_SECOND);
    for (int i = 100; i < 110; ++i)
      ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
    EXPECT_EQ(t.count(GST_MESSAGE_ERROR), 0);
  }
  const std::vector<locomotion::TruthFrame> lines = locomotion::read_truth(json);
  ASSERT_EQ(lines.size(), 30u);
  for (size_t k = 0; k < lines.size(); ++k) {
    const int expected = k < 10 ? int(k) : k < 20 ? int(k) - 10 : 100 + int(k) - 20;
    EXPECT_EQ(lines[k].frame, expected) << "line " << k;
    ASSERT_TRUE(lines[k].pts.has_value());
    EXPECT_EQ(*lines[k].pts, std::int64_t(gst_util_uint64_scale(expected, GST_SECOND, 25)))
        << "line " << k << ": the frame number is the pts' frame";
  }
  // The offline file holds the frames since the last seek, numbered the same way.
  const std::vector<locomotion::TruthFrame> off = locomotion::read_truth(offline);
  ASSERT_EQ(off.size(), 10u);
  for (size_t k = 0; k < off.size(); ++k) {
    EXPECT_EQ(off[k].frame, 100 + int(k));
    ASSERT_TRUE(off[k].pts.has_value());
    EXPECT_EQ(*off[k].pts, std::int64_t(gst_util_uint64_scale(100 + k, GST_SECOND, 25)));
  }
}

// Issue 17: a full disk's error did not name the file.
TEST(LocomotionDecode, AFullDiskErrorNamesTheFile)
{
  if (!fs::exists("/dev/full"))
    GTEST_SKIP() << "no /dev/full here";
  Harness t("latency=0 json-location=/dev/full");
  gst_harness_set_src_caps_str(t.h, kCaps);
  EXPECT_EQ(gst_harness_push(t.h, frame(0)), GST_FLOW_ERROR);
  const std::string error = first_message(t.bus, GST_MESSAGE_ERROR);
  EXPECT_NE(error.find("\"/dev/full\""), std::string::npos) << error;
  EXPECT_NE(error.find("disk may be full"), std::string::npos) << error;
}

// Issue 17: framerate=2147483647/1 froze the phases at W11-W13; it is refused, saying why.
TEST(LocomotionDecode, AFrameRateNoCameraCapturesAtIsRefused)
{
  Harness t("framerate=2147483647/1");
  gst_harness_set_src_caps_str(t.h, kCaps);
  EXPECT_EQ(gst_harness_push(t.h, frame(0)), GST_FLOW_ERROR);
  const std::string error = first_message(t.bus, GST_MESSAGE_ERROR);
  EXPECT_NE(error.find("not a capture rate"), std::string::npos) << error;
  EXPECT_NE(error.find("framerate property"), std::string::npos) << error;
}

// Issue 17: a model whose walking speed is 1e308 m/s was accepted; it fails at start, naming
// the measure.
TEST(LocomotionDecode, AModelThatIsNoPersonIsRefusedAtStart)
{
  std::ifstream in(source_file("data/locomotion-model.json"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t walk = text.find("\"walk\":{");
  ASSERT_NE(walk, std::string::npos);
  const std::string key = "\"speed\":{\"mean\":";
  const size_t at = text.find(key, walk);
  ASSERT_NE(at, std::string::npos);
  const size_t from = at + key.size(), to = text.find(',', from);
  text.replace(from, to - from, "1e308");
  const std::string path = (temp_dir("model") / "fast.json").string();
  std::ofstream(path) << text;

  GstElement *e = gst_parse_launch(("locomotiondecode model=" + path).c_str(), nullptr);
  ASSERT_NE(e, nullptr);
  GstBus *bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
  const std::string error = first_message(bus, GST_MESSAGE_ERROR);
  EXPECT_NE(error.find("walking speed is 1e+308 m/s"), std::string::npos) << error;
  EXPECT_NE(error.find(path), std::string::npos) << error;
  gst_element_set_state(e, GST_STATE_NULL);
  gst_object_unref(e);
  gst_object_unref(bus);
}

// Frames missing from the stream (a live source that fell behind, bgsub answering QoS): the
// frames that come keep their numbers in the video, in the streaming and the offline JSON Lines
// alike; the decoder goes through the missing ones (DecodePipeline.FramesLostBeforeTheChainAre-
// DecodedThrough checks the phases), but nothing is released or written for a frame that never
// came.
TEST(LocomotionDecode, FramesMissingFromTheStreamAreDecodedThrough)
{
  const fs::path dir = temp_dir("gap");
  const std::string json = (dir / "out.jsonl").string();
  const std::string offline = (dir / "offline.jsonl").string();
  {
    Harness t("latency=5 json-location=\"" + json + "\" offline-json-location=\"" + offline + "\"");
    gst_harness_set_src_caps_str(t.h, kCaps);
    guint pushed = 0;
    for (int i = 0; i < 60; ++i)
      if (i < 20 || i >= 27) {
        ASSERT_EQ(gst_harness_push(t.h, frame(i)), GST_FLOW_OK);
        ++pushed;
      }
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_eos()));
    ASSERT_EQ(gst_harness_buffers_received(t.h), pushed) << "a buffer out for each in";
    for (guint k = 0; k < pushed; ++k) {
      GstBuffer *b = gst_harness_pull(t.h);
      const GstLocoStateMeta *m = gst_buffer_get_loco_state_meta(b);
      EXPECT_TRUE(m && m->n_states == 1) << "buffer " << k;
      gst_buffer_unref(b);
    }
  }
  for (const std::string &path : {json, offline}) {
    const std::vector<locomotion::TruthFrame> lines = locomotion::read_truth(path);
    ASSERT_EQ(lines.size(), 53u) << path << ": a line for each frame that came";
    for (size_t k = 0; k < lines.size(); ++k) {
      const int expected = k < 20 ? int(k) : int(k) + 7;
      EXPECT_EQ(lines[k].frame, expected) << path;
      ASSERT_TRUE(lines[k].pts.has_value());
      EXPECT_EQ(*lines[k].pts, std::int64_t(gst_util_uint64_scale(expected, GST_SECOND, 25)));
      EXPECT_EQ(lines[k].tracks.size(), 1u) << path << ": frame " << expected;
    }
  }
}
