// SPDX-License-Identifier: LGPL-2.1-or-later
// Faults in a running chain (issue 15): frame size, format and frame rate changing mid-stream
// through every element, flushing seeks while locomotiondecode holds frames, EOS right after a
// flush, stopping before EOS, NULL <-> PLAYING a hundred times with data flowing, every state
// change of each element, pausing with frames held and a downstream error while they are. Each must
// give correct output or a clear error, never a crash or a hang.
#include "../common/test_data.hpp"
#include "loco_test_utils.hpp"
#include <gst/app/gstappsink.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_writer.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace
{

std::string env(const char *name)
{
  const char *v = std::getenv(name);
  return v ? v : "";
}

fs::path test_dir(const std::string &name)
{
  const fs::path dir = fs::path(env("LOCOMOTION_BUILD_DIR")) / "tests" / "faults" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs a pipeline to its end; its error, or "".
std::string run_to_end(const std::string &launch)
{
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  if (!pipe || err) {
    const std::string e = err ? err->message : "cannot build " + launch;
    g_clear_error(&err);
    return e;
  }
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *m = gst_bus_timed_pop_filtered(bus, 120 * GST_SECOND,
                                             GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  std::string error = !m ? "no EOS within 120 s" : "";
  if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    error = e->message;
    g_error_free(e);
  }
  if (m)
    gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
  return error;
}

// walk_stand_run.json (320x240, 25 fps, 175 frames: walk 3 s, stand 2 s, run 2 s), rendered
// once per test run, and its frames as raw I420: read by rawvideoparse, whose pads are always
// there (decodebin's appear at each start, and gst_parse_launch links them only the first time).
fs::path scene()
{
  static const fs::path dir = [] {
    const fs::path d = test_dir("scene");
    locomotion::render_scene(
        locomotion::load_scene(env("LOCOMOTION_SOURCE_DIR") + "/tests/scenes/walk_stand_run.json"),
        d.string());
    const std::string error =
        run_to_end("filesrc location=\"" + (d / "video.avi").string() +
                   "\" ! decodebin ! videoconvert ! video/x-raw,format=I420 ! filesink "
                   "location=\"" +
                   (d / "frames.i420").string() + "\"");
    EXPECT_EQ(error, "");
    return d;
  }();
  return dir;
}

// The first error on a bus, popped ("" when none).
std::string take_error(GstBus *bus)
{
  std::string first;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    if (first.empty())
      first = loco_test::message_text(m);
    gst_message_unref(m);
  }
  return first;
}

// The JSON Lines file's frames, in order.
std::vector<long> frames_of(const fs::path &file)
{
  std::vector<long> frames;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    frames.push_back(j.at("frame").get<long>());
  }
  return frames;
}

struct Pipeline {
  GstElement *pipe = nullptr;
  GstElement *sink = nullptr;
  GstBus *bus = nullptr;
  explicit Pipeline(const std::string &launch)
  {
    GError *err = nullptr;
    pipe = gst_parse_launch(launch.c_str(), &err);
    EXPECT_TRUE(pipe && !err) << (err ? err->message : "") << "\n" << launch;
    g_clear_error(&err);
    if (pipe) {
      sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
      bus = gst_element_get_bus(pipe);
    }
  }
  ~Pipeline()
  {
    if (!pipe)
      return;
    gst_element_set_state(pipe, GST_STATE_NULL);
    if (sink)
      gst_object_unref(sink);
    gst_object_unref(bus);
    gst_object_unref(pipe);
  }
  GstElement *get(const char *name) { return gst_bin_get_by_name(GST_BIN(pipe), name); }
};

// The chain on the rendered scene, sizes and format set by the capsfilters "size" and "format";
// from the AVI file through decodebin, or (raw) from its raw frames.
std::string chain(const std::string &decode_extra, const std::string &sink, bool raw = false)
{
  const fs::path dir = scene();
  const std::string source =
      raw ? "filesrc location=\"" + (dir / "frames.i420").string() +
                "\" ! rawvideoparse format=i420 width=320 height=240 framerate=25/1"
          : "filesrc location=\"" + (dir / "video.avi").string() + "\" ! decodebin";
  return source +
         " ! videoscale ! videoconvert ! capsfilter name=size "
         "caps=video/x-raw,width=320,height=240 "
         "! videoconvert ! capsfilter name=format caps=video/x-raw,format=BGRx ! bgsub ! "
         "humantrack camera=\"" +
         (dir / "camera.yml").string() + "\" ! motionflow ! locomotiondecode " + decode_extra +
         " ! skeletonoverlay ! " + sink;
}

void set_caps(Pipeline &p, const char *filter, const char *caps)
{
  GstElement *f = p.get(filter);
  GstCaps *c = gst_caps_from_string(caps);
  g_object_set(f, "caps", c, nullptr);
  gst_caps_unref(c);
  gst_object_unref(f);
}

} // namespace

// The format changes mid-stream, then the frame size: every element follows. Another format of
// the same frames keeps the background, the tracks and the decoding going (the same person, no
// gap); a new size restarts them (bgsub's model, humantrack's camera and tracker, motionflow's
// previous frame, the decoder), and the person, standing then, is found again once they run.
// Each frame leaves at its own size with metas of that size, and the stream ends without error.
TEST(Faults, FormatAndFrameSizeChangeMidStreamInEveryElement)
{
  REQUIRE_MOCAP();
  const fs::path dir = test_dir("caps-change");
  const fs::path json = dir / "states.jsonl";
  Pipeline p(chain("json-location=\"" + json.string() + "\"", "appsink name=sink sync=false"));
  ASSERT_NE(p.sink, nullptr);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  int n = 0, mismatched = 0;
  // Per frame out: its format, width and the decoded track ids.
  std::vector<std::string> formats;
  std::vector<int> widths;
  std::vector<std::vector<guint>> ids;
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(p.sink))) {
    GstVideoInfo info;
    ASSERT_TRUE(gst_video_info_from_caps(&info, gst_sample_get_caps(sample)));
    formats.push_back(GST_VIDEO_INFO_NAME(&info));
    widths.push_back(GST_VIDEO_INFO_WIDTH(&info));
    GstBuffer *buf = gst_sample_get_buffer(sample);
    const GstLocoMaskMeta *mask = gst_buffer_get_loco_mask_meta(buf);
    const GstLocoTrackMeta *tracks = gst_buffer_get_loco_track_meta(buf);
    const GstLocoStateMeta *states = gst_buffer_get_loco_state_meta(buf);
    EXPECT_TRUE(mask && tracks && states) << "frame " << n;
    if (mask && (int(mask->frame_width) != GST_VIDEO_INFO_WIDTH(&info) ||
                 int(mask->frame_height) != GST_VIDEO_INFO_HEIGHT(&info)))
      ++mismatched;
    if (tracks)
      for (guint i = 0; i < tracks->n_tracks; ++i) {
        const GstLocoTrack &t = tracks->tracks[i];
        if (t.x + t.w > GST_VIDEO_INFO_WIDTH(&info) + 1 ||
            t.y + t.h > GST_VIDEO_INFO_HEIGHT(&info) + 1)
          ++mismatched;
      }
    ids.emplace_back();
    for (guint i = 0; states && i < states->n_states; ++i)
      ids.back().push_back(states->states[i].tracking_id);
    gst_sample_unref(sample);
    ++n;
    // Counted as frames leave: locomotiondecode holds some, so a change lands a few later.
    if (n == 45)
      set_caps(p, "format", "video/x-raw,format=I420");
    if (n == 100)
      set_caps(p, "size", "video/x-raw,width=240,height=180");
  }
  EXPECT_EQ(take_error(p.bus), "");
  EXPECT_TRUE(gst_app_sink_is_eos(GST_APP_SINK(p.sink)));
  ASSERT_EQ(n, 175) << "every frame leaves";
  EXPECT_EQ(mismatched, 0) << "metas of another size than their frame";
  // Where each change landed.
  const int to_i420 = int(std::find(formats.begin(), formats.end(), "I420") - formats.begin());
  const int to_small = int(std::find(widths.begin(), widths.end(), 240) - widths.begin());
  ASSERT_GT(to_i420, 45);
  ASSERT_LT(to_i420, 75);
  ASSERT_GT(to_small, 100);
  ASSERT_LT(to_small, 125);
  std::printf("format changed at frame %d, size at frame %d\n", to_i420, to_small);
  // The person walking through the format change is decoded on every frame of it, one id: from
  // 15 frames before it leaves locomotiondecode (where it reached the elements before, which
  // hold no frames) to 10 after.
  const size_t from = size_t(to_i420) - 15;
  ASSERT_EQ(ids[from].size(), 1u) << "decoded before the format change";
  const guint id = ids[from][0];
  for (size_t k = from; k < size_t(to_i420) + 10; ++k)
    EXPECT_EQ(ids[k], std::vector<guint>{id}) << "frame " << k;
  // At the new size, decoded again once they run.
  int decoded_small = 0;
  for (int k = to_small; k < n; ++k)
    decoded_small += !ids[size_t(k)].empty();
  EXPECT_GT(decoded_small, 10) << "decoded at 240x180";
  // The JSON Lines file has every frame once, in order.
  const std::vector<long> frames = frames_of(json);
  ASSERT_EQ(frames.size(), 175u);
  for (size_t k = 0; k < frames.size(); ++k)
    EXPECT_EQ(frames[k], long(k));
}

// Flushing seeks while locomotiondecode holds frames (latency=20, real seeks on the file): the
// held frames are dropped, decoding restarts where the seek lands, frame numbers follow the
// stream position, and the stream ends.
TEST(Faults, FlushingSeeksWhileFramesAreHeld)
{
  REQUIRE_MOCAP();
  const fs::path dir = test_dir("seeks");
  const fs::path json = dir / "states.jsonl", offline = dir / "offline.jsonl";
  Pipeline p(chain("latency=20 json-location=\"" + json.string() + "\" offline-json-location=\"" +
                       offline.string() + "\"",
                   "appsink name=sink sync=false"));
  ASSERT_NE(p.sink, nullptr);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  int n = 0, seeks = 0;
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(p.sink))) {
    gst_sample_unref(sample);
    ++n;
    // Back to 1 s after 60 frames out, then forward to 5 s 30 frames later.
    if (n == 60 || n == 90) {
      const GstClockTime to = n == 60 ? GST_SECOND : 5 * GST_SECOND;
      ASSERT_TRUE(gst_element_seek_simple(
          p.pipe, GST_FORMAT_TIME, GstSeekFlags(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE), to));
      ++seeks;
    }
    ASSERT_LT(n, 1000) << "the stream does not end";
  }
  EXPECT_EQ(take_error(p.bus), "");
  EXPECT_TRUE(gst_app_sink_is_eos(GST_APP_SINK(p.sink)));
  EXPECT_EQ(seeks, 2);
  // Each run of the file is consecutive; after the first seek the frames start again at 25
  // (1 s), after the second at 125 (5 s), and the last frame is the scene's last.
  const std::vector<long> frames = frames_of(json);
  ASSERT_FALSE(frames.empty());
  std::vector<long> starts{frames.front()};
  for (size_t k = 1; k < frames.size(); ++k)
    if (frames[k] != frames[k - 1] + 1)
      starts.push_back(frames[k]);
  EXPECT_EQ(starts, (std::vector<long>{0, 25, 125}));
  EXPECT_EQ(frames.back(), 174);
  EXPECT_EQ(size_t(n), frames.size()) << "a line per frame that left";
  // The offline file: the frames since the last seek, whole.
  const std::vector<long> off = frames_of(offline);
  ASSERT_EQ(off.size(), 50u);
  EXPECT_EQ(off.front(), 125);
  EXPECT_EQ(off.back(), 174);
}

// A frame i of one person walking along +X at 1.4 m/s, 8 m in front of the default camera, as
// humantrack would leave it for locomotiondecode.
GstBuffer *tracked_frame(int i)
{
  GstBuffer *buf = gst_buffer_new_allocate(nullptr, 320 * 240, nullptr);
  gst_buffer_memset(buf, 0, 90, 320 * 240);
  GST_BUFFER_PTS(buf) = gst_util_uint64_scale(i, GST_SECOND, 25);
  GST_BUFFER_DURATION(buf) = GST_SECOND / 25;
  const GstLocoTrack t = loco_test::walker_track(i);
  gst_buffer_add_loco_track_meta(buf, &t, 1);
  return buf;
}

// EOS right after a flush, with 20 frames held and none pushed since (with and without the
// segment a seek sends): no held frame leaves, EOS does, no error, and the whole-sequence
// output is complete under its own name (the frames since the flush: none).
TEST(Faults, EosRightAfterAFlush)
{
  for (const bool segment : {true, false}) {
    SCOPED_TRACE(segment ? "flush, segment, EOS" : "flush, EOS");
    const fs::path dir = test_dir(segment ? "eos-after-flush-segment" : "eos-after-flush");
    const fs::path json = dir / "states.jsonl", offline = dir / "offline.jsonl";
    const std::string desc = "locomotiondecode latency=20 camera=\"" +
                             env("LOCOMOTION_SOURCE_DIR") +
                             "/examples/cameras/default.yml\" json-location=\"" + json.string() +
                             "\" offline-json-location=\"" + offline.string() + "\"";
    GstHarness *h = gst_harness_new_parse(desc.c_str());
    GstBus *bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=320,height=240,framerate=25/1");
    for (int i = 0; i < 30; ++i)
      ASSERT_EQ(gst_harness_push(h, tracked_frame(i)), GST_FLOW_OK);
    EXPECT_EQ(gst_harness_buffers_received(h), 10u) << "20 held";
    ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_start()));
    ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
    if (segment) {
      GstSegment seg;
      gst_segment_init(&seg, GST_FORMAT_TIME);
      ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_segment(&seg)));
    }
    ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_eos()));
    EXPECT_EQ(gst_harness_buffers_received(h), 10u) << "the held frames were dropped";
    bool eos = false;
    while (GstEvent *e = gst_harness_try_pull_event(h)) {
      eos = eos || GST_EVENT_TYPE(e) == GST_EVENT_EOS;
      gst_event_unref(e);
    }
    EXPECT_TRUE(eos) << "EOS went on";
    EXPECT_EQ(take_error(bus), "");
    gst_element_set_bus(h->element, nullptr);
    gst_object_unref(bus);
    gst_harness_teardown(h);
    const std::vector<long> lines = frames_of(json);
    ASSERT_EQ(lines.size(), 10u);
    for (size_t k = 0; k < lines.size(); ++k)
      EXPECT_EQ(lines[k], long(k));
    ASSERT_TRUE(fs::exists(offline)) << "the offline file takes its name at EOS";
    EXPECT_TRUE(frames_of(offline).empty());
    for (const fs::directory_entry &e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos)
          << e.path().filename();
  }
}

// locomotiondecode alone in a harness, writing its outputs into dir.
GstHarness *decode_harness(const fs::path &dir, GstBus *bus)
{
  const std::string desc = "locomotiondecode latency=5 camera=\"" + env("LOCOMOTION_SOURCE_DIR") +
                           "/examples/cameras/default.yml\" json-location=\"" +
                           (dir / "states.jsonl").string() + "\" offline-json-location=\"" +
                           (dir / "offline.jsonl").string() + "\" bvh-location=\"" +
                           (dir / "track-%u.bvh").string() + "\"";
  GstHarness *h = gst_harness_new_parse(desc.c_str());
  gst_element_set_bus(h->element, bus);
  gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=320,height=240,framerate=25/1");
  return h;
}

// Stopped (set to NULL) before EOS: the whole-sequence outputs were never complete, so none is
// left under its name nor under a temporary one, and a warning says why and what to do.
TEST(Faults, StoppedBeforeEosLeavesNoOfflineFileAndSaysSo)
{
  const fs::path dir = test_dir("stopped-before-eos");
  GstBus *bus = gst_bus_new();
  GstHarness *h = decode_harness(dir, bus);
  for (int i = 0; i < 30; ++i)
    ASSERT_EQ(gst_harness_push(h, tracked_frame(i)), GST_FLOW_OK);
  gst_element_set_state(h->element, GST_STATE_NULL);
  std::string warning;
  while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
    const std::string w = loco_test::message_text(m);
    if (w.find("stopped before EOS") != std::string::npos)
      warning = w;
    gst_message_unref(m);
  }
  EXPECT_EQ(take_error(bus), "");
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
  EXPECT_NE(warning.find("offline.jsonl\" was not written"), std::string::npos) << warning;
  EXPECT_NE(warning.find("gst-launch-1.0 -e"), std::string::npos) << warning;
  std::vector<std::string> names;
  for (const fs::directory_entry &e : fs::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"states.jsonl"}) << "only the streaming output";
  EXPECT_EQ(frames_of(dir / "states.jsonl").size(), 25u) << "the frames that left";
}

// EOS, a seek back, more frames and EOS again: the offline file keeps both passes (as when it
// was written in place), under its name, and each BVH file is whole.
TEST(Faults, OfflineFileKeepsEveryPassAcrossASecondEos)
{
  const fs::path dir = test_dir("two-passes");
  GstBus *bus = gst_bus_new();
  GstHarness *h = decode_harness(dir, bus);
  for (int i = 0; i < 20; ++i)
    ASSERT_EQ(gst_harness_push(h, tracked_frame(i)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_eos()));
  ASSERT_TRUE(fs::exists(dir / "offline.jsonl")) << "named at the first EOS";
  EXPECT_EQ(frames_of(dir / "offline.jsonl").size(), 20u);
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_flush_stop(TRUE)));
  GstSegment seg;
  gst_segment_init(&seg, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_segment(&seg)));
  for (int i = 0; i < 12; ++i)
    ASSERT_EQ(gst_harness_push(h, tracked_frame(i)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_eos()));
  EXPECT_EQ(take_error(bus), "");
  gst_element_set_bus(h->element, nullptr);
  gst_object_unref(bus);
  gst_harness_teardown(h);
  const std::vector<long> off = frames_of(dir / "offline.jsonl");
  ASSERT_EQ(off.size(), 32u);
  EXPECT_EQ(off[19], 19);
  EXPECT_EQ(off[20], 0) << "the second pass follows the first";
  EXPECT_EQ(off[31], 11);
  for (const fs::directory_entry &e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos)
        << e.path().filename();
  ASSERT_TRUE(fs::exists(dir / "track-7.bvh"));
}

// NULL -> PLAYING -> NULL a hundred times, each time with frames through the whole chain:
// every cycle passes data, no error, no hang; the JSON Lines file of the last cycle is whole.
TEST(Faults, NullToPlayingAHundredTimesWithData)
{
  REQUIRE_MOCAP();
  const fs::path dir = test_dir("state-cycles");
  const fs::path json = dir / "states.jsonl";
  Pipeline p(chain("json-location=\"" + json.string() + "\"",
                   "fakesink name=sink sync=false signal-handoffs=true", true));
  ASSERT_NE(p.sink, nullptr);
  std::atomic<int> buffers{0};
  g_signal_connect(p.sink, "handoff",
                   G_CALLBACK(+[](GstElement *, GstBuffer *, GstPad *, gpointer count) {
                     ++*static_cast<std::atomic<int> *>(count);
                   }),
                   &buffers);
  int cycles = 0;
  for (; cycles < 100; ++cycles) {
    const int before = buffers;
    ASSERT_NE(gst_element_set_state(p.pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE)
        << "cycle " << cycles << ": " << take_error(p.bus);
    // A few frames through, longer on some cycles so that the decoder holds and releases.
    const int want = before + 3 + (cycles % 4) * 5;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (buffers < want && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ASSERT_GE(buffers, want) << "cycle " << cycles << ": no data within 30 s";
    ASSERT_EQ(gst_element_set_state(p.pipe, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
    const std::string error = take_error(p.bus);
    ASSERT_EQ(error, "") << "cycle " << cycles;
  }
  EXPECT_EQ(cycles, 100);
  const std::vector<long> frames = frames_of(json);
  for (size_t k = 0; k < frames.size(); ++k)
    EXPECT_EQ(frames[k], long(k)) << "the last cycle's file starts afresh, in order";
}

// GStreamer's generic state-change check, for each of the five elements alone (no data): every
// transition up and down, twice, and straight jumps NULL -> PLAYING -> NULL, all succeed.
TEST(Faults, EveryElementGoesThroughEveryStateChange)
{
  for (const char *factory :
       {"bgsub", "humantrack", "motionflow", "locomotiondecode", "skeletonoverlay"}) {
    SCOPED_TRACE(factory);
    GstElement *e = gst_element_factory_make(factory, nullptr);
    ASSERT_NE(e, nullptr);
    GstBus *bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    const GstState up[] = {GST_STATE_READY, GST_STATE_PAUSED, GST_STATE_PLAYING};
    const GstState down[] = {GST_STATE_PAUSED, GST_STATE_READY, GST_STATE_NULL};
    for (int round = 0; round < 2; ++round) {
      for (GstState s : up)
        EXPECT_NE(gst_element_set_state(e, s), GST_STATE_CHANGE_FAILURE)
            << gst_element_state_get_name(s);
      for (GstState s : down)
        EXPECT_EQ(gst_element_set_state(e, s), GST_STATE_CHANGE_SUCCESS)
            << gst_element_state_get_name(s);
    }
    EXPECT_NE(gst_element_set_state(e, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
    EXPECT_EQ(gst_element_set_state(e, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
    EXPECT_EQ(take_error(bus), "");
    gst_element_set_bus(e, nullptr);
    gst_object_unref(bus);
    gst_object_unref(e);
  }
}

// Paused for a while with frames held in locomotiondecode, then played on: every frame leaves
// once, in order, and the stream ends.
TEST(Faults, PausingWithHeldFramesLosesNone)
{
  REQUIRE_MOCAP();
  const fs::path dir = test_dir("pause");
  const fs::path json = dir / "states.jsonl";
  Pipeline p(
      chain("latency=20 json-location=\"" + json.string() + "\"", "appsink name=sink sync=false"));
  ASSERT_NE(p.sink, nullptr);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  int n = 0;
  GstClockTime last = GST_CLOCK_TIME_NONE;
  int out_of_order = 0;
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(p.sink))) {
    const GstClockTime pts = GST_BUFFER_PTS(gst_sample_get_buffer(sample));
    out_of_order += GST_CLOCK_TIME_IS_VALID(last) && pts <= last;
    last = pts;
    gst_sample_unref(sample);
    ++n;
    if (n % 50 == 0) {
      ASSERT_NE(gst_element_set_state(p.pipe, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      ASSERT_NE(gst_element_set_state(p.pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
    }
  }
  EXPECT_EQ(take_error(p.bus), "");
  EXPECT_TRUE(gst_app_sink_is_eos(GST_APP_SINK(p.sink)));
  EXPECT_EQ(n, 175);
  EXPECT_EQ(out_of_order, 0);
  EXPECT_EQ(frames_of(json).size(), 175u);
}

// A downstream element fails while locomotiondecode holds frames: the error is the downstream
// one, it reaches the bus, the stream stops, and the pipeline shuts down without a hang; the
// JSON Lines file holds the frames that left, whole.
TEST(Faults, ADownstreamErrorWhileFramesAreHeld)
{
  REQUIRE_MOCAP();
  const fs::path dir = test_dir("downstream-error");
  const fs::path json = dir / "states.jsonl";
  Pipeline p(chain("latency=20 json-location=\"" + json.string() + "\"",
                   "identity error-after=30 ! fakesink name=sink sync=false"));
  ASSERT_NE(p.sink, nullptr);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  GstMessage *m = gst_bus_timed_pop_filtered(p.bus, 60 * GST_SECOND,
                                             GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  ASSERT_NE(m, nullptr) << "neither an error nor EOS within 60 s";
  ASSERT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_ERROR);
  EXPECT_EQ(std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))).rfind("identity", 0), 0u)
      << loco_test::message_text(m);
  gst_message_unref(m);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(gst_element_set_state(p.pipe, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  const std::vector<long> frames = frames_of(json);
  ASSERT_GE(frames.size(), 29u);
  EXPECT_LE(frames.size(), 31u) << "frames after the error were not written";
  for (size_t k = 0; k < frames.size(); ++k)
    EXPECT_EQ(frames[k], long(k));
}

// The frame rate changes mid-stream (videorate, 25 to 10 fps): the decoder restarts at the new
// rate, every frame out carries its metas, the person is decoded again at 10 fps, and the JSON
// Lines file numbers the frames in order without repeats.
TEST(Faults, FrameRateChangeMidStream)
{
  REQUIRE_MOCAP();
  const fs::path dir = test_dir("rate-change");
  const fs::path json = dir / "states.jsonl";
  const fs::path s = scene();
  Pipeline p("filesrc location=\"" + (s / "video.avi").string() +
             "\" ! decodebin ! videoconvert ! videorate ! capsfilter name=rate "
             "caps=video/x-raw,framerate=25/1 ! bgsub ! humantrack camera=\"" +
             (s / "camera.yml").string() + "\" ! motionflow ! locomotiondecode json-location=\"" +
             json.string() + "\" ! appsink name=sink sync=false");
  ASSERT_NE(p.sink, nullptr);
  gst_element_set_state(p.pipe, GST_STATE_PLAYING);
  int n = 0, without_metas = 0, decoded_slow = 0;
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(p.sink))) {
    GstVideoInfo info;
    ASSERT_TRUE(gst_video_info_from_caps(&info, gst_sample_get_caps(sample)));
    GstBuffer *buf = gst_sample_get_buffer(sample);
    const GstLocoStateMeta *states = gst_buffer_get_loco_state_meta(buf);
    without_metas += !states || !gst_buffer_get_loco_track_meta(buf);
    decoded_slow += GST_VIDEO_INFO_FPS_N(&info) == 10 && states && states->n_states > 0;
    gst_sample_unref(sample);
    if (++n == 60)
      set_caps(p, "rate", "video/x-raw,framerate=10/1");
  }
  EXPECT_EQ(take_error(p.bus), "");
  EXPECT_TRUE(gst_app_sink_is_eos(GST_APP_SINK(p.sink)));
  EXPECT_EQ(without_metas, 0);
  // 60 frames and more at 25 fps, the rest of the 7 s at 10 fps.
  EXPECT_GT(n, 90);
  EXPECT_LT(n, 130);
  EXPECT_GT(decoded_slow, 10) << "decoded again at 10 fps";
  const std::vector<long> frames = frames_of(json);
  EXPECT_EQ(frames.size(), size_t(n));
  for (size_t k = 1; k < frames.size(); ++k)
    EXPECT_GT(frames[k], frames[k - 1]) << "line " << k;
}
