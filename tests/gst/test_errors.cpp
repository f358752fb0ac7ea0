// SPDX-License-Identifier: LGPL-2.1-or-later
// Errors inside the elements reach the bus instead of hanging the pipeline (issue 15): an
// exception thrown while tracking, settings changed from another thread while frames flow
// (the object lock is never held around code that can throw, allocate a pool or post), and a
// bgsub scale too small for the frames refused saying why and what to set.
#include "loco_test_utils.hpp"
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <string>
#include <thread>

using namespace loco_test;

namespace
{

// Long enough for a loaded machine, far below meson's timeout.
constexpr auto kPatience = std::chrono::seconds(30);

// What an element said on its bus.
struct Said {
  std::string error, warning; // "message | debug"; "" when none
};

Said take_messages(GstBus *bus)
{
  Said said;
  while (GstMessage *m =
             gst_bus_pop_filtered(bus, GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_WARNING))) {
    std::string &slot = GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR ? said.error : said.warning;
    if (slot.empty())
      slot = loco_test::message_text(m);
    gst_message_unref(m);
  }
  return said;
}

// Runs work in another thread and waits for it at most kPatience. Work still running then is
// a deadlock: its streaming thread holds locks the teardown would wait for, so the test
// process stops here, saying so, rather than hang until meson's timeout.
template <typename F> auto within_patience(const char *what, F work) -> decltype(work())
{
  auto done = std::async(std::launch::async, work);
  if (done.wait_for(kPatience) != std::future_status::ready) {
    std::fprintf(stderr, "DEADLOCK: %s did not return within %lld s\n", what,
                 static_cast<long long>(kPatience.count()));
    std::fflush(stderr);
    std::_Exit(1);
  }
  return done.get();
}

struct Harness {
  GstHarness *h;
  GstBus *bus;
  explicit Harness(const std::string &launch)
      : h(gst_harness_new_parse(launch.c_str())), bus(gst_bus_new())
  {
    gst_element_set_bus(h->element, bus);
  }
  // The element of this factory in the harness's bin, with a reference.
  GstElement *find(const char *factory) { return gst_harness_find_element(h, factory); }
  ~Harness()
  {
    gst_element_set_bus(h->element, nullptr);
    gst_object_unref(bus);
    gst_harness_teardown(h);
  }
};

// A 320x240 BGR frame of the moving-square scene.
GstBuffer *square_frame(const cv::Mat &background, int i)
{
  GstVideoInfo info;
  gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, background.cols, background.rows);
  cv::Rect square;
  return buffer_from_bgr(moving_square_frame(background, i, 10, square), info, i);
}

} // namespace

// The case: bgsub scale=0.05 on 320x240 frames processed them at 16x12, where a person is
// a few pixels: nothing was ever tracked (earlier, humantrack stopped with "Tracking failed." for
// any scale below 1, issue 17). Now bgsub refuses it when the caps are known, naming the scale,
// the size it would give and the smallest scale that works for these frames.
TEST(BgSubErrors, ScaleTooSmallForTheFramesIsRefusedAtNegotiation)
{
  GError *err = nullptr;
  GstElement *pipe =
      gst_parse_launch("videotestsrc num-buffers=20 ! video/x-raw,width=320,height=240 ! "
                       "videoconvert ! bgsub scale=0.05 ! humantrack ! fakesink",
                       &err);
  ASSERT_TRUE(pipe && !err) << (err ? err->message : "");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *m = gst_bus_timed_pop_filtered(bus, GST_SECOND * kPatience.count(),
                                             GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  ASSERT_NE(m, nullptr) << "neither an error nor EOS";
  ASSERT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_ERROR) << "the stream ran to its end";
  const std::string said = loco_test::message_text(m);
  EXPECT_EQ(std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(m))).rfind("bgsub", 0), 0u) << said;
  EXPECT_NE(said.find("bgsub scale=0.05 is too small for 320x240 frames"), std::string::npos)
      << said;
  EXPECT_NE(said.find("16x12"), std::string::npos) << said;
  EXPECT_NE(said.find("Set scale=0.50 or more"), std::string::npos) << said;
  EXPECT_EQ(said.find("Tracking failed"), std::string::npos) << said;
  gst_message_unref(m);
  gst_object_unref(bus);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(pipe);
}

// The smallest scale the message names works on those frames: the square is found in the mask.
TEST(BgSubErrors, TheScaleTheMessageNamesWorks)
{
  Harness t("bgsub scale=0.5");
  gst_harness_set_src_caps_str(t.h, caps_string("BGR", 320, 240).c_str());
  const cv::Mat bg = make_background({320, 240});
  GstBuffer *last = nullptr;
  for (int i = 0; i < 40; ++i) {
    GstBuffer *out = gst_harness_push_and_pull(t.h, square_frame(bg, i));
    ASSERT_NE(out, nullptr);
    if (last)
      gst_buffer_unref(last);
    last = out;
  }
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(last);
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->mask_width, 160u);
  EXPECT_EQ(meta->mask_height, 120u);
  EXPECT_EQ(meta->n_blobs, 1u);
  EXPECT_TRUE(take_messages(t.bus).error.empty());
  gst_buffer_unref(last);
}

// Set while frames flow, a scale too small for them is refused with a warning that names the
// fix; the scale in use stays, and so do the masks.
TEST(BgSubErrors, ScaleTooSmallSetInPlayingWarnsAndKeepsTheScaleInUse)
{
  Harness t("bgsub");
  gst_harness_set_src_caps_str(t.h, caps_string("BGR", 320, 240).c_str());
  const cv::Mat bg = make_background({320, 240});
  for (int i = 0; i < 5; ++i)
    gst_buffer_unref(gst_harness_push_and_pull(t.h, square_frame(bg, i)));
  GstElement *bgsub = t.find("bgsub");
  g_object_set(bgsub, "scale", 0.1, nullptr);
  const Said said = take_messages(t.bus);
  EXPECT_NE(said.warning.find("bgsub scale=0.1 is too small for 320x240 frames; scale 1 stays"),
            std::string::npos)
      << said.warning;
  EXPECT_NE(said.warning.find("Set scale=0.50 or more"), std::string::npos) << said.warning;
  gdouble scale = 0;
  g_object_get(bgsub, "scale", &scale, nullptr);
  EXPECT_DOUBLE_EQ(scale, 1.0);
  GstBuffer *out = gst_harness_push_and_pull(t.h, square_frame(bg, 5));
  ASSERT_NE(out, nullptr);
  GstLocoMaskMeta *meta = gst_buffer_get_loco_mask_meta(out);
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->mask_width, 320u);
  gst_buffer_unref(out);
  // A scale that fits is taken.
  g_object_set(bgsub, "scale", 0.5, nullptr);
  out = gst_harness_push_and_pull(t.h, square_frame(bg, 6));
  ASSERT_NE(out, nullptr);
  meta = gst_buffer_get_loco_mask_meta(out);
  ASSERT_NE(meta, nullptr);
  EXPECT_EQ(meta->mask_width, 160u);
  gst_buffer_unref(out);
  gst_object_unref(bgsub);
  EXPECT_TRUE(take_messages(t.bus).error.empty());
}

// Properties that rebuild bgsub's model and pool, set from another thread over and over while
// frames flow (a control thread tuning a running pipeline): every frame comes out with its mask
// and nothing waits forever on the object lock.
TEST(BgSubErrors, SettingsChangedWhileFramesFlowNeverBlock)
{
  Harness t("bgsub");
  gst_harness_set_src_caps_str(t.h, caps_string("BGR", 320, 240).c_str());
  const cv::Mat bg = make_background({320, 240});
  std::atomic<bool> stop{false};
  GstElement *bgsub = t.find("bgsub");
  std::atomic<int> changes{0};
  std::thread control([&] {
    for (int k = 0; !stop; ++k, ++changes) {
      g_object_set(bgsub, "method", k % 2, "history", 100 + k % 50, "scale", k % 3 ? 1.0 : 0.5,
                   "learning-rate", k % 4 ? -1.0 : 0.02, "min-blob-area", 50 + k % 60, nullptr);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const int masks = within_patience("pushing frames while properties change", [&] {
    int n = 0;
    for (int i = 0; i < 120; ++i) {
      GstBuffer *out = gst_harness_push_and_pull(t.h, square_frame(bg, i));
      if (!out)
        break;
      n += gst_buffer_get_loco_mask_meta(out) != nullptr;
      gst_buffer_unref(out);
    }
    return n;
  });
  stop = true;
  control.join();
  gst_object_unref(bgsub);
  EXPECT_EQ(masks, 120);
  EXPECT_GT(changes, 10) << "the settings changed while frames flowed";
  EXPECT_TRUE(take_messages(t.bus).error.empty());
}

// An exception in the tracker (here a mask meta made for 640x480 frames on 320x240 buffers, as a
// broken element between bgsub and humantrack would leave it) stops the pipeline with an error
// that carries the reason, and does not hang the streaming thread.
TEST(HumanTrackErrors, AnExceptionWhileTrackingIsAnErrorWithItsReason)
{
  Harness t("humantrack");
  gst_harness_set_src_caps_str(t.h, "video/x-raw,format=GRAY8,width=320,height=240,framerate=10/1");
  GstBuffer *in = gst_buffer_new_allocate(nullptr, 320 * 240, nullptr);
  gst_buffer_memset(in, 0, 0, 320 * 240);
  GST_BUFFER_PTS(in) = 0;
  GstBuffer *mask = gst_buffer_new_allocate(nullptr, 640 * 480, nullptr);
  gst_buffer_memset(mask, 0, 0, 640 * 480);
  gst_buffer_add_loco_mask_meta(in, mask, 640, 480, 640, 640, 480);
  gst_buffer_unref(mask);
  const GstFlowReturn ret = within_patience("humantrack on a mask of another size",
                                            [&] { return gst_harness_push(t.h, in); });
  EXPECT_EQ(ret, GST_FLOW_ERROR);
  const Said said = take_messages(t.bus);
  EXPECT_NE(said.error.find("Tracking failed: person detector: mask of 640x480"), std::string::npos)
      << said.error;
  EXPECT_NE(said.error.find("does not cover the camera's 320x240 image"), std::string::npos)
      << said.error;
}

// humantrack's and motionflow's settings changed from another thread while frames flow: no
// frame is lost and nothing blocks.
TEST(HumanTrackErrors, SettingsChangedWhileFramesFlowNeverBlock)
{
  Harness t("bgsub ! humantrack ! motionflow");
  gst_harness_set_src_caps_str(t.h, caps_string("BGR", 320, 240).c_str());
  const cv::Mat bg = make_background({320, 240});
  std::atomic<bool> stop{false};
  GstElement *track = gst_harness_find_element(t.h, "humantrack");
  GstElement *flow = gst_harness_find_element(t.h, "motionflow");
  ASSERT_TRUE(track && flow);
  std::atomic<int> changes{0};
  std::thread control([&] {
    for (int k = 0; !stop; ++k, ++changes) {
      g_object_set(track, "gate-distance", 1.0 + 0.1 * (k % 5), "confirm-frames", 3 + k % 3,
                   "max-height", 2.0 + 0.1 * (k % 3), nullptr);
      g_object_set(flow, "block-size", 5 + 2 * (k % 3), "method", k % 2, "step", 1 + k % 3,
                   nullptr);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const int passed = within_patience("pushing frames while properties change", [&] {
    int n = 0;
    for (int i = 0; i < 80; ++i) {
      GstBuffer *out = gst_harness_push_and_pull(t.h, square_frame(bg, i));
      if (!out)
        break;
      n += gst_buffer_get_loco_track_meta(out) != nullptr &&
           gst_buffer_get_loco_flow_meta(out) != nullptr;
      gst_buffer_unref(out);
    }
    return n;
  });
  stop = true;
  control.join();
  gst_object_unref(track);
  gst_object_unref(flow);
  EXPECT_EQ(passed, 80);
  EXPECT_GT(changes, 10) << "the settings changed while frames flowed";
  const Said said = take_messages(t.bus);
  EXPECT_TRUE(said.error.empty()) << said.error;
}
