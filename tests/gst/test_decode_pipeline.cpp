// SPDX-License-Identifier: LGPL-2.1-or-later
// The whole chain with real gst-launch-1.0 on a rendered walk → stand → run scene: modes and
// phases against the scene's truth, the bus messages, the JSON Lines and BVH outputs.
#include <glib.h>
#include "../common/test_data.hpp"
#include "loco_test_utils.hpp"
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <locomotion/bvh.hpp>
#include <locomotion/cadence.hpp>
#include <locomotion/decode_metrics.hpp>
#include <locomotion/skeleton.hpp>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_truth.hpp>
#include <locomotion/synth_writer.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{

std::string env(const char *name)
{
  const char *v = std::getenv(name);
  return v ? v : "";
}

struct SpawnResult {
  int status = -1;
  std::string out, err;
};

// Runs a command line (no shell) and collects what it printed.
SpawnResult spawn(const std::vector<std::string> &argv)
{
  std::vector<char *> args;
  for (const std::string &a : argv)
    args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  SpawnResult r;
  gchar *out = nullptr, *err = nullptr;
  GError *error = nullptr;
  if (!g_spawn_sync(nullptr, args.data(), nullptr, G_SPAWN_SEARCH_PATH, nullptr, nullptr, &out,
                    &err, &r.status, &error)) {
    r.err = error->message;
    g_error_free(error);
    return r;
  }
  r.out = out ? out : "";
  r.err = err ? err : "";
  g_free(out);
  g_free(err);
  return r;
}

// Every frame of a pipeline ending in "appsink name=sink", as BGRx images.
std::vector<cv::Mat> pull_frames(const std::string &launch, std::string &error)
{
  std::vector<cv::Mat> frames;
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  if (!pipe || err) {
    error = err ? err->message : "cannot build the pipeline";
    g_clear_error(&err);
    if (pipe)
      gst_object_unref(pipe);
    return frames;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(sink))) {
    GstVideoInfo info;
    gst_video_info_from_caps(&info, gst_sample_get_caps(sample));
    GstVideoFrame vf;
    if (gst_video_frame_map(&vf, &info, gst_sample_get_buffer(sample), GST_MAP_READ)) {
      const cv::Mat view(GST_VIDEO_FRAME_HEIGHT(&vf), GST_VIDEO_FRAME_WIDTH(&vf), CV_8UC4,
                         GST_VIDEO_FRAME_PLANE_DATA(&vf, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&vf, 0));
      frames.push_back(view.clone());
      gst_video_frame_unmap(&vf);
    }
    gst_sample_unref(sample);
  }
  error = loco_test::take_pipeline_error(pipe);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  return frames;
}

// A fresh folder LOCOMOTION_BUILD_DIR/tests/NAME for a test's files.
fs::path fresh_dir(const std::string &name)
{
  const fs::path dir = fs::path(env("LOCOMOTION_BUILD_DIR")) / "tests" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The scene file tests/scenes/FILE of the source tree.
locomotion::Scene test_scene(const std::string &file)
{
  return locomotion::load_scene(env("LOCOMOTION_SOURCE_DIR") + "/tests/scenes/" + file);
}

} // namespace

// Walk 3 s, stand 2 s, run 2 s (tests/scenes/walk_stand_run.json; not used to choose any
// parameter): the chain says walk, stand and run in that order with phases advancing, posts the
// mode changes, and writes every frame to JSON Lines and the motion to a readable BVH file.
TEST(DecodePipeline, WalkStandRunIsRecognised)
{
  REQUIRE_MOCAP();
  const fs::path dir = fresh_dir("decode-walk-stand-run");
  const locomotion::Scene scene = test_scene("walk_stand_run.json");
  locomotion::render_scene(scene, dir.string());

  const std::string json = (dir / "out.jsonl").string();
  const std::string offline = (dir / "offline.jsonl").string();
  const std::string bvh = (dir / "track-%u.bvh").string();
  const SpawnResult r = spawn({"gst-launch-1.0",
                               "-m",
                               "filesrc",
                               "location=" + (dir / "video.avi").string(),
                               "!",
                               "decodebin",
                               "!",
                               "videoconvert",
                               "!",
                               "bgsub",
                               "!",
                               "humantrack",
                               "camera=" + (dir / "camera.yml").string(),
                               "!",
                               "motionflow",
                               "!",
                               "locomotiondecode",
                               "json-location=" + json,
                               "offline-json-location=" + offline,
                               "smooth-phase=true",
                               "bvh-location=" + bvh,
                               "!",
                               "fakesink"});
  ASSERT_EQ(r.status, 0) << r.out << r.err;

  const std::vector<locomotion::TruthFrame> truth =
      locomotion::read_truth((dir / "truth.jsonl").string());
  const std::vector<locomotion::TruthFrame> decoded = locomotion::read_truth(json);
  ASSERT_EQ(decoded.size(), truth.size()) << "a JSON line for every frame";

  locomotion::DecodeScoreParams p;
  p.fps = scene.fps;
  const locomotion::DecodeScores s = locomotion::score_decoding(truth, decoded, p);
  const locomotion::DecodeScores off =
      locomotion::score_decoding(truth, locomotion::read_truth(offline), p);
  std::printf("streaming: %d frames, mode accuracy %.3f, phase median %.2f, within +-1 %.3f\n",
              s.scored, s.mode_accuracy, s.phase.median, s.phase.within1);
  std::printf("offline smoothed: %d frames, mode accuracy %.3f, phase median %.2f, within +-1 "
              "%.3f\n",
              off.scored, off.mode_accuracy, off.phase.median, off.phase.within1);
  // Measured: 101 frames scored, mode accuracy 0.901 streaming and offline, phases within ±1
  // 0.922 streaming and 0.824 offline smoothed (0.765 / 0.867 with the tracker's speed and
  // P(o | stand) = 1). The stop is decided 0.3 s late: on this small 320×240 view the tracker
  // loses the feet when the person stops.
  EXPECT_GT(s.scored, int(truth.size()) / 2) << "the person is decoded most of the time";
  EXPECT_GE(s.mode_accuracy, 0.6);
  EXPECT_GE(s.phase.within1, 0.7);
  EXPECT_GE(off.mode_accuracy, 0.6);
  EXPECT_GE(off.phase.within1, 0.75);
  for (int m = 0; m < 3; ++m)
    EXPECT_GT(s.confusion[size_t(m)][size_t(m)], 0) << "mode " << m << " recognised somewhere";

  // While the person walks and is decoded as walking, the phase moves forward: the mean step
  // per frame is positive and not above the model's 16 / (1.047 s × 25 fps) = 0.61 phases by
  // much (measured 0.53 over 40 frames). A step of half a cycle (the fixed-lag decision swapping
  // the legs) counts forward: the chain only moves on, so it went round.
  double steps = 0;
  int pairs = 0;
  for (size_t i = 1; i < decoded.size(); ++i) {
    if (decoded[i].tracks.empty() || decoded[i - 1].tracks.empty())
      continue;
    const locomotion::TruthTrack &a = decoded[i - 1].tracks[0], &b = decoded[i].tracks[0];
    if (a.id != b.id || a.mode != locomotion::Mode::Walk || b.mode != locomotion::Mode::Walk ||
        truth[i].tracks.empty() || truth[i].tracks[0].mode != locomotion::Mode::Walk)
      continue;
    const int step = ((b.phase - a.phase) % 16 + 16 + 7) % 16 - 7; // in [-7, 8]
    steps += step;
    ++pairs;
  }
  ASSERT_GT(pairs, 15);
  std::printf("walking: mean phase step %.3f per frame over %d frames\n", steps / pairs, pairs);
  EXPECT_GT(steps / pairs, 0.2);
  EXPECT_LT(steps / pairs, 0.9);

  // The bus saw the changes: first walk, later stand, later run.
  const size_t walk = r.out.find("mode=(string)walk");
  const size_t stand = r.out.find("mode=(string)stand", walk == std::string::npos ? 0 : walk);
  const size_t run = r.out.find("mode=(string)run", stand == std::string::npos ? 0 : stand);
  EXPECT_NE(walk, std::string::npos) << r.out;
  EXPECT_NE(stand, std::string::npos);
  EXPECT_NE(run, std::string::npos);

  // One BVH per decoded track, readable by this project's reader, with a frame per frame of the
  // track's life.
  int files = 0;
  for (const fs::directory_entry &e : fs::directory_iterator(dir))
    if (e.path().extension() == ".bvh") {
      ++files;
      const locomotion::BvhClip clip = locomotion::read_bvh(e.path().string());
      EXPECT_NO_THROW(locomotion::map_joints(clip));
      EXPECT_NEAR(clip.frame_time, 1.0 / scene.fps, 1e-6);
      EXPECT_GT(clip.frame_count(), 0);
    }
  EXPECT_GE(files, 1);
}

// The whole chain ending in skeletonoverlay draws the decoded skeleton where the person's true
// legs are: around most true hip, knee and ankle positions some pixels changed colour.
TEST(DecodePipeline, OverlayDrawsTheSkeletonOnThePerson)
{
  REQUIRE_MOCAP();
  const fs::path dir = fresh_dir("decode-overlay");
  const locomotion::Scene scene = test_scene("walk_stand_run.json");
  locomotion::render_scene(scene, dir.string());
  const std::string video = (dir / "video.avi").string(), camera = (dir / "camera.yml").string();
  std::string error;
  const std::vector<cv::Mat> plain =
      pull_frames("filesrc location=\"" + video +
                      "\" ! decodebin ! videoconvert ! video/x-raw,format=BGRx ! "
                      "appsink name=sink sync=false",
                  error);
  ASSERT_EQ(error, "");
  const std::vector<cv::Mat> drawn = pull_frames(
      "filesrc location=\"" + video +
          "\" ! decodebin ! videoconvert ! bgsub ! humantrack camera=\"" + camera +
          "\" ! motionflow ! locomotiondecode ! skeletonoverlay show-boxes=false "
          "show-labels=false ! videoconvert ! video/x-raw,format=BGRx ! appsink name=sink "
          "sync=false",
      error);
  ASSERT_EQ(error, "");
  const std::vector<locomotion::TruthFrame> truth =
      locomotion::read_truth((dir / "truth.jsonl").string());
  ASSERT_EQ(plain.size(), truth.size());
  ASSERT_EQ(drawn.size(), truth.size());

  const locomotion::Joint legs[] = {locomotion::Joint::LHip,   locomotion::Joint::RHip,
                                    locomotion::Joint::LKnee,  locomotion::Joint::RKnee,
                                    locomotion::Joint::LAnkle, locomotion::Joint::RAnkle};
  int checked = 0, marked = 0, frames_drawn = 0;
  long stray = 0, pixels = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    cv::Mat diff;
    cv::absdiff(plain[i], drawn[i], diff);
    const bool any = cv::countNonZero(diff.reshape(1) > 40) > 0;
    frames_drawn += any;
    if (truth[i].tracks.empty() || !any)
      continue;
    // Away from the person (their box widened by 8 px) nothing is drawn.
    cv::Mat away(diff.rows, diff.cols, CV_8UC1, cv::Scalar(255));
    const cv::Rect box = truth[i].tracks[0].bbox;
    away(cv::Rect(box.x - 8, box.y - 8, box.width + 16, box.height + 16) &
         cv::Rect(0, 0, diff.cols, diff.rows))
        .setTo(0);
    cv::Mat any_channel;
    cv::reduce(cv::Mat(diff.reshape(1, diff.rows * diff.cols) > 40), any_channel, 1,
               cv::REDUCE_MAX);
    stray += cv::countNonZero(any_channel.reshape(1, diff.rows) & away);
    pixels += cv::countNonZero(away);
    for (locomotion::Joint j : legs) {
      const cv::Point2d p = truth[i].tracks[0].joints2d[size_t(j)];
      const cv::Rect around =
          cv::Rect(int(p.x) - 4, int(p.y) - 4, 9, 9) & cv::Rect(0, 0, diff.cols, diff.rows);
      if (around.empty())
        continue;
      ++checked;
      marked += cv::countNonZero(diff(around).reshape(1) > 40) > 0;
    }
  }
  std::printf("skeleton drawn on %d of %zu frames; %d of %d true leg joints have drawn pixels "
              "within 4 px\n",
              frames_drawn, truth.size(), marked, checked);
  std::printf("changed pixels away from the person: %ld of %ld\n", stray, pixels);
  // Measured: drawn on 141 of 175 frames (those with a decoded track), 844 of 846 joints marked.
  EXPECT_GT(frames_drawn, int(truth.size()) / 2);
  ASSERT_GT(checked, 300);
  EXPECT_GE(double(marked) / checked, 0.9);
  EXPECT_LT(double(stray) / double(pixels), 0.002);
}

// bgsub scale=0.5 and 0.25 through the whole chain (gst-launch-1.0): the modes decoded are close
// to those at full size (issue 17: humantrack stopped the pipeline on the first frame). Rendered
// at 640x480, so that at scale 0.25 the person is still some 8 px wide in the mask.
TEST(DecodePipeline, BgsubScaleDecodesAsAtFullSize)
{
  REQUIRE_MOCAP();
  const fs::path dir = fresh_dir("decode-bgsub-scale");
  locomotion::Scene scene = test_scene("walk_stand_run.json");
  scene.camera = scene.camera.resized({640, 480});
  locomotion::render_scene(scene, dir.string());
  const std::vector<locomotion::TruthFrame> truth =
      locomotion::read_truth((dir / "truth.jsonl").string());
  locomotion::DecodeScoreParams p;
  p.fps = scene.fps;

  std::vector<locomotion::DecodeScores> scores;
  for (const char *scale : {"1", "0.5", "0.25"}) {
    const std::string json = (dir / (std::string("scale-") + scale + ".jsonl")).string();
    const SpawnResult r = spawn({"gst-launch-1.0",
                                 "filesrc",
                                 "location=" + (dir / "video.avi").string(),
                                 "!",
                                 "decodebin",
                                 "!",
                                 "videoconvert",
                                 "!",
                                 "bgsub",
                                 std::string("scale=") + scale,
                                 "!",
                                 "humantrack",
                                 "camera=" + (dir / "camera.yml").string(),
                                 "!",
                                 "motionflow",
                                 "!",
                                 "locomotiondecode",
                                 "json-location=" + json,
                                 "!",
                                 "fakesink"});
    ASSERT_EQ(r.status, 0) << "scale " << scale << ": " << r.out << r.err;
    const std::vector<locomotion::TruthFrame> decoded = locomotion::read_truth(json);
    ASSERT_EQ(decoded.size(), truth.size()) << "scale " << scale << ": a line for every frame";
    scores.push_back(locomotion::score_decoding(truth, decoded, p));
    std::printf("scale %s: %d frames scored, mode accuracy %.3f, phase within +-1 %.3f\n", scale,
                scores.back().scored, scores.back().mode_accuracy, scores.back().phase.within1);
  }
  for (size_t i = 1; i < scores.size(); ++i) {
    SCOPED_TRACE("scale " + std::to_string(i == 1 ? 0.5 : 0.25));
    EXPECT_GE(scores[i].scored, scores[0].scored * 8 / 10) << "decoded about as often";
    EXPECT_GE(scores[i].mode_accuracy, scores[0].mode_accuracy - 0.1);
    for (int m = 0; m < 3; ++m)
      EXPECT_GT(scores[i].confusion[size_t(m)][size_t(m)], 0) << "mode " << m << " recognised";
  }
}

// A person on a treadmill from the first frame (tests/scenes/treadmill_small.json: a walk, then a
// run, never leaving the spot, 15 degrees off side-on). The background model learns them into
// the background: with bgsub's defaults nobody is found. With in-place-time=1 they are tracked,
// and with speed-prior=false decoded as walking, then running, at the cadence of the truth.
TEST(DecodePipeline, TreadmillRunIsTrackedWithItsCadence)
{
  REQUIRE_MOCAP();
  const fs::path dir = fresh_dir("decode-treadmill");
  const locomotion::Scene scene = test_scene("treadmill_small.json");
  locomotion::render_scene(scene, dir.string());
  const std::vector<locomotion::TruthFrame> truth =
      locomotion::read_truth((dir / "truth.jsonl").string());
  // The truth stays on its spot while its phase turns.
  ASSERT_FALSE(truth.front().tracks.empty());
  ASSERT_FALSE(truth.back().tracks.empty());
  EXPECT_LT((truth.back().tracks[0].ground - truth.front().tracks[0].ground).norm(), 0.05);

  auto decode = [&](const std::string &bgsub_props, const std::string &json) {
    std::vector<std::string> argv = {"gst-launch-1.0",
                                     "filesrc",
                                     "location=" + (dir / "video.avi").string(),
                                     "!",
                                     "decodebin",
                                     "!",
                                     "videoconvert",
                                     "!",
                                     "bgsub"};
    if (!bgsub_props.empty())
      argv.push_back(bgsub_props);
    for (const std::string &a :
         {std::string("!"), std::string("humantrack"), "camera=" + (dir / "camera.yml").string(),
          std::string("!"), std::string("motionflow"), std::string("!"),
          std::string("locomotiondecode"), std::string("speed-prior=false"),
          "json-location=" + json, std::string("!"), std::string("fakesink")})
      argv.push_back(a);
    const SpawnResult r = spawn(argv);
    EXPECT_EQ(r.status, 0) << r.out << r.err;
    return locomotion::read_truth(json);
  };
  auto seen = [](const std::vector<locomotion::TruthFrame> &frames) {
    return std::count_if(frames.begin(), frames.end(),
                         [](const locomotion::TruthFrame &f) { return !f.tracks.empty(); });
  };

  const std::string plain = (dir / "default.jsonl").string();
  EXPECT_EQ(seen(decode("", plain)), 0) << "the model learns the person into the background";

  const std::string json = (dir / "in-place.jsonl").string();
  const std::vector<locomotion::TruthFrame> decoded = decode("in-place-time=1", json);
  ASSERT_EQ(decoded.size(), truth.size());
  locomotion::DecodeScoreParams p;
  p.fps = scene.fps;
  const locomotion::DecodeScores s = locomotion::score_decoding(truth, decoded, p);
  std::printf("treadmill: %ld of %zu frames tracked, %d scored, mode accuracy %.3f\n",
              long(seen(decoded)), truth.size(), s.scored, s.mode_accuracy);
  // Measured: 186 of 225 frames tracked (from 1.5 s on), mode right on 98 % of the scored ones.
  EXPECT_GE(seen(decoded), long(truth.size()) * 7 / 10);
  EXPECT_GE(s.mode_accuracy, 0.9);
  EXPECT_GT(s.confusion[0][0], 0) << "the walk is decoded as walking";
  EXPECT_GT(s.confusion[1][1], 0) << "the run is decoded as running";

  // The gait phase, whichever leg leads: seen 15 degrees off side-on, facing the camera with
  // the legs swapped fits the legs as well as facing away (README: a mirror ambiguity), so the
  // phase is scored modulo half a cycle.
  int moving = 0, within1 = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].tracks.empty() || decoded[i].tracks.empty())
      continue;
    const locomotion::TruthTrack &t = truth[i].tracks[0], &d = decoded[i].tracks[0];
    if (t.mode == locomotion::Mode::Stand || d.mode != t.mode)
      continue;
    const int e = ((d.phase - t.phase) % 8 + 8) % 8;
    ++moving;
    within1 += e <= 1 || e >= 7;
  }
  std::printf("phase within +-1 modulo half a cycle: %d of %d\n", within1, moving);
  ASSERT_GT(moving, 100);
  EXPECT_GE(double(within1) / moving, 0.8);

  // Cadence: the decoder's against the truth's, measured alike (CadenceMeter over the true
  // phase), on the running frames from 1 s after the run began.
  std::vector<double> cadence(truth.size(), 0.0);
  std::ifstream in(json);
  std::string line;
  for (size_t i = 0; std::getline(in, line) && i < cadence.size(); ++i) {
    const nlohmann::json j = nlohmann::json::parse(line);
    ASSERT_TRUE(j["tracks"].is_array());
    for (const auto &t : j["tracks"]) {
      ASSERT_TRUE(t.contains("cadence")) << "line " << i + 1;
      cadence[i] = t["cadence"].get<double>();
    }
  }
  locomotion::CadenceMeter truth_meter(50, 12);
  int run_frames = 0, close = 0;
  double run_began = -1;
  for (size_t i = 0; i < truth.size(); ++i) {
    const locomotion::TruthTrack &t = truth[i].tracks.at(0);
    const double true_cadence =
        truth_meter.push(std::int64_t(i), t.mode != locomotion::Mode::Stand, t.phi, scene.fps);
    if (t.mode == locomotion::Mode::Run && run_began < 0)
      run_began = double(i);
    if (run_began < 0 || double(i) < run_began + scene.fps || decoded[i].tracks.empty())
      continue;
    ++run_frames;
    close += std::abs(cadence[i] - true_cadence) <= 0.1 * true_cadence;
    if (i + 1 == truth.size())
      std::printf("running cadence at the end: %.1f steps/min decoded, %.1f true\n", cadence[i],
                  true_cadence);
  }
  ASSERT_GT(run_frames, 50);
  std::printf("running cadence within 10 %% of the truth on %d of %d frames\n", close, run_frames);
  EXPECT_GE(double(close) / run_frames, 0.9);
}

namespace
{

// Runs a pipeline to its end, dropping before the element named "first" the buffers for which
// drop(n) holds (n counts the buffers that reached it): as a live source that falls behind,
// or bgsub answering QoS, loses frames. Empty on success, else the error.
std::string run_dropping(const std::string &launch, const std::function<bool(int)> &drop)
{
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  if (!pipe || err) {
    const std::string what = err ? err->message : "cannot build the pipeline";
    g_clear_error(&err);
    if (pipe)
      gst_object_unref(pipe);
    return what;
  }
  GstElement *first = gst_bin_get_by_name(GST_BIN(pipe), "first");
  GstPad *pad = gst_element_get_static_pad(first, "sink");
  struct Dropper {
    std::function<bool(int)> drop;
    int n = 0;
  } dropper{drop};
  gst_pad_add_probe(
      pad, GST_PAD_PROBE_TYPE_BUFFER,
      [](GstPad *, GstPadProbeInfo *, gpointer data) {
        Dropper *d = static_cast<Dropper *>(data);
        return d->drop(d->n++) ? GST_PAD_PROBE_DROP : GST_PAD_PROBE_OK;
      },
      &dropper, nullptr);
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  GstBus *bus = gst_element_get_bus(pipe);
  GstMessage *m = gst_bus_timed_pop_filtered(bus, 300 * GST_SECOND,
                                             GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  std::string error = m ? "" : "no end within 300 s";
  if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    GError *e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    error = e ? e->message : "error";
    g_clear_error(&e);
  }
  if (m)
    gst_message_unref(m);
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pad);
  gst_object_unref(first);
  gst_object_unref(pipe);
  return error;
}

} // namespace

// Frames lost before the chain (every third of frames 25-99 of tests/scenes/walk_stand_run.json,
// while the person walks and stops): each frame that came is decoded under its own number, and
// against the truth its mode and phase are as right as with every frame (measured: mode 0.989
// and phase within +-1 0.857 of 92 scored frames, against 0.971 and 0.793 of 102: the phase
// moves on through the missing frames at the walker's pace). Decoded as if consecutive, the
// frames after the first gap would take the numbers of the missing ones.
TEST(DecodePipeline, FramesLostBeforeTheChainAreDecodedThrough)
{
  REQUIRE_MOCAP();
  const fs::path dir = fresh_dir("decode-frames-lost");
  const locomotion::Scene scene = test_scene("walk_stand_run.json");
  locomotion::render_scene(scene, dir.string());
  const std::vector<locomotion::TruthFrame> truth =
      locomotion::read_truth((dir / "truth.jsonl").string());
  auto lost = [](int n) { return n >= 25 && n < 100 && n % 3 == 0; };
  locomotion::DecodeScoreParams p;
  p.fps = scene.fps;
  std::vector<locomotion::DecodeScores> scores;
  for (bool drop : {false, true}) {
    const std::string json = (dir / (drop ? "gapped.jsonl" : "whole.jsonl")).string();
    const std::string error =
        run_dropping("filesrc location=\"" + (dir / "video.avi").string() +
                         "\" ! decodebin ! videoconvert ! bgsub name=first ! humantrack camera=\"" +
                         (dir / "camera.yml").string() +
                         "\" ! motionflow ! locomotiondecode "
                         "json-location=\"" +
                         json + "\" ! fakesink",
                     [&](int n) { return drop && lost(n); });
    ASSERT_EQ(error, "");
    const std::vector<locomotion::TruthFrame> decoded = locomotion::read_truth(json);
    std::vector<locomotion::TruthFrame> came;
    for (const locomotion::TruthFrame &f : truth)
      if (!drop || !lost(f.frame))
        came.push_back(f);
    ASSERT_EQ(decoded.size(), came.size()) << "a line for each frame that came";
    for (size_t i = 0; i < decoded.size(); ++i)
      ASSERT_EQ(decoded[i].frame, came[i].frame) << "numbered as in the video";
    scores.push_back(locomotion::score_decoding(came, decoded, p));
    std::printf("%s: %d frames scored, mode accuracy %.3f, phase within +-1 %.3f\n",
                drop ? "every third of frames 25-99 lost" : "every frame", scores.back().scored,
                scores.back().mode_accuracy, scores.back().phase.within1);
  }
  EXPECT_GE(scores[1].mode_accuracy, scores[0].mode_accuracy - 0.05);
  EXPECT_GE(scores[1].phase.within1, scores[0].phase.within1 - 0.1);
}
