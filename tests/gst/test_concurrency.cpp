// SPDX-License-Identifier: LGPL-2.1-or-later
// Concurrency (issue 15): an application with several cameras runs several whole chains
// (bgsub ! humantrack ! motionflow ! locomotiondecode ! skeletonoverlay) in one process at once.
// Eight and then two chains, each in its own thread, on two rendered scenes with four settings;
// every chain's outputs (its JSON Lines files, and per frame its track and state metas and a
// hash of the drawn frame) must be byte-identical to the same chain run alone. The eight run
// first in the process, so that the elements' classes, the metas' types and everything the
// plugin initialises on first use are initialised by eight threads at once.
#include "../common/test_data.hpp"
#include <gst/app/gstappsink.h>
#include <gst/gst.h>
#include <gst/locomotion/locomotion.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_writer.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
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

fs::path test_root()
{
  return fs::path(env("LOCOMOTION_BUILD_DIR")) / "tests" / "concurrency";
}

// A scene rendered once per test run into test_root()/NAME: video.avi and camera.yml.
fs::path scene(const std::string &name)
{
  static std::map<std::string, fs::path> rendered;
  auto it = rendered.find(name);
  if (it != rendered.end())
    return it->second;
  const fs::path dir = test_root() / ("scene-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  locomotion::render_scene(
      locomotion::load_scene(env("LOCOMOTION_SOURCE_DIR") + "/tests/scenes/" + name + ".json"),
      dir.string());
  return rendered[name] = dir;
}

// One chain's settings: a scene and the properties that differ between chains.
struct ChainSpec {
  std::string scene, bgsub, humantrack, motionflow, decode;
};

// Four settings on two scenes (crossing_small: 160x120, 75 frames, two people; walk_small:
// 320x240, 100 frames, one), so that chains that shared state would not agree by chance.
const std::vector<ChainSpec> &specs()
{
  static const std::vector<ChainSpec> s = {
      {"crossing_small", "", "", "", ""},
      {"walk_small", "method=knn", "", "method=dis", "smooth-phase=true"},
      {"crossing_small", "method=knn scale=1.0", "confirm-frames=5", "method=dis", "latency=5"},
      {"walk_small", "", "confirm-frames=4", "", "smooth-phase=true latency=3"},
  };
  return s;
}

// What a chain produced: its JSON Lines files and its metas and drawn frames as text.
struct ChainResult {
  std::string error;
  std::string json, offline, frames;
  int n_frames = 0;
  std::chrono::steady_clock::time_point started, ended;
};

std::string read_file(const fs::path &path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// FNV-1a over the visible bytes of each row of the frame's planes (never the stride's padding).
unsigned long long frame_hash(const GstVideoFrame &vf)
{
  unsigned long long h = 1469598103934665603ull;
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(&vf); ++p) {
    const guint8 *data = static_cast<const guint8 *>(GST_VIDEO_FRAME_PLANE_DATA(&vf, p));
    const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&vf, p);
    const int comp = int(p); // planar formats: component p lies in plane p; packed: one plane
    const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(&vf, comp);
    const int bytes =
        GST_VIDEO_FRAME_COMP_WIDTH(&vf, comp) * GST_VIDEO_FRAME_COMP_PSTRIDE(&vf, comp);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < bytes; ++c) {
        h ^= data[size_t(r) * size_t(stride) + size_t(c)];
        h *= 1099511628211ull;
      }
  }
  return h;
}

// One line per frame: its time, every field of its tracks and states (floats as %a, exact), and
// the hash of the frame skeletonoverlay drew.
std::string describe(GstSample *sample)
{
  GstBuffer *buf = gst_sample_get_buffer(sample);
  std::string line;
  char s[256];
  std::snprintf(s, sizeof s, "pts %" G_GUINT64_FORMAT, GST_BUFFER_PTS(buf));
  line += s;
  if (const GstLocoTrackMeta *tm = gst_buffer_get_loco_track_meta(buf))
    for (guint i = 0; i < tm->n_tracks; ++i) {
      const GstLocoTrack &t = tm->tracks[i];
      std::snprintf(s, sizeof s,
                    " | track %u %d %" G_GUINT64_FORMAT " %" G_GUINT64_FORMAT
                    " %a %a %a %a %a %a %a %a %a %a %a %a %a %a %a %a",
                    t.tracking_id, int(t.status), t.first_seen, t.last_seen, t.x, t.y, t.w, t.h,
                    t.foot_x, t.foot_y, t.head_x, t.head_y, t.ground_x, t.ground_y, t.height, t.vx,
                    t.vy, t.speed, t.heading, t.confidence);
      line += s;
    }
  if (const GstLocoStateMeta *sm = gst_buffer_get_loco_state_meta(buf))
    for (guint i = 0; i < sm->n_states; ++i) {
      const GstLocoState &st = sm->states[i];
      std::snprintf(s, sizeof s, " | state %u %d %u %u %a %a", st.tracking_id, int(st.mode),
                    st.phase, st.state, st.phi, st.confidence);
      line += s;
      for (int j = 0; j < GST_LOCO_N_JOINTS; ++j) {
        std::snprintf(s, sizeof s, " %a %a %a %a %a", st.joints3d[j][0], st.joints3d[j][1],
                      st.joints3d[j][2], st.joints2d[j][0], st.joints2d[j][1]);
        line += s;
      }
    }
  GstVideoInfo info;
  GstVideoFrame vf;
  if (gst_video_info_from_caps(&info, gst_sample_get_caps(sample)) &&
      gst_video_frame_map(&vf, &info, buf, GST_MAP_READ)) {
    std::snprintf(s, sizeof s, " | %s %dx%d %016llx", GST_VIDEO_INFO_NAME(&info),
                  GST_VIDEO_INFO_WIDTH(&info), GST_VIDEO_INFO_HEIGHT(&info), frame_hash(vf));
    line += s;
    gst_video_frame_unmap(&vf);
  } else {
    line += " | unmapped";
  }
  return line + "\n";
}

// Released once every chain of a run has built its pipeline, so that they start together.
class StartGate
{
public:
  explicit StartGate(int n) : waiting_(n) {}
  void arrive_and_wait()
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (--waiting_ == 0)
      cv_.notify_all();
    else
      cv_.wait(lock, [this] { return waiting_ == 0; });
  }

private:
  std::mutex mutex_;
  std::condition_variable cv_;
  int waiting_;
};

// Runs chain `spec` to its end, writing into dir; the gate (if any) is passed once the pipeline
// is built, before it plays.
ChainResult run_chain(const ChainSpec &spec, const fs::path &dir, StartGate *gate)
{
  ChainResult r;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path in = scene(spec.scene);
  const fs::path json = dir / "states.jsonl", offline = dir / "offline.jsonl";
  const std::string launch = "filesrc location=\"" + (in / "video.avi").string() +
                             "\" ! decodebin ! videoconvert ! video/x-raw,format=BGRx ! bgsub " +
                             spec.bgsub + " ! humantrack camera=\"" + (in / "camera.yml").string() +
                             "\" " + spec.humantrack + " ! motionflow " + spec.motionflow +
                             " ! locomotiondecode json-location=\"" + json.string() +
                             "\" offline-json-location=\"" + offline.string() + "\" " +
                             spec.decode + " ! skeletonoverlay ! appsink name=sink sync=false";
  GError *err = nullptr;
  GstElement *pipe = gst_parse_launch(launch.c_str(), &err);
  if (gate)
    gate->arrive_and_wait();
  r.started = std::chrono::steady_clock::now();
  if (!pipe || err) {
    r.error = err ? err->message : "cannot build " + launch;
    g_clear_error(&err);
    if (pipe)
      gst_object_unref(pipe);
    r.ended = r.started;
    return r;
  }
  GstElement *sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
  gst_element_set_state(pipe, GST_STATE_PLAYING);
  while (GstSample *sample = gst_app_sink_pull_sample(GST_APP_SINK(sink))) {
    r.frames += describe(sample);
    ++r.n_frames;
    gst_sample_unref(sample);
  }
  r.ended = std::chrono::steady_clock::now();
  GstBus *bus = gst_element_get_bus(pipe);
  if (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
    GError *e = nullptr;
    gchar *dbg = nullptr;
    gst_message_parse_error(m, &e, &dbg);
    r.error = std::string(e->message) + ": " + (dbg ? dbg : "");
    g_error_free(e);
    g_free(dbg);
    gst_message_unref(m);
  }
  gst_object_unref(bus);
  if (!gst_app_sink_is_eos(GST_APP_SINK(sink)) && r.error.empty())
    r.error = "the stream stopped before EOS";
  // NULL writes the whole-sequence file (at EOS it is already there) and closes both files.
  gst_element_set_state(pipe, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(pipe);
  r.json = read_file(json);
  r.offline = read_file(offline);
  return r;
}

// Each setting run alone (once per test run), the reference for every concurrent chain.
const ChainResult &solo(size_t spec)
{
  static std::map<size_t, ChainResult> done;
  auto it = done.find(spec);
  if (it == done.end())
    it = done.emplace(spec, run_chain(specs()[spec], test_root() / ("solo-" + std::to_string(spec)),
                                      nullptr))
             .first;
  return it->second;
}

// The first line where two texts differ, for the failure message.
std::string first_difference(const std::string &a, const std::string &b)
{
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = bool(std::getline(sa, la)), gb = bool(std::getline(sb, lb));
    if (!ga && !gb)
      return "no difference";
    if (!ga || !gb || la != lb)
      return "line " + std::to_string(line) + ":\n  alone:      " + (ga ? la : "(end)") +
             "\n  concurrent: " + (gb ? lb : "(end)");
  }
}

// N chains (chain i has setting i % 4) in N threads at once; then each setting alone; each
// chain's outputs equal its setting's solo outputs byte for byte.
void run_concurrently(int n)
{
  // The scenes are rendered before any chain starts (rendering is not what is under test).
  for (const ChainSpec &s : specs())
    scene(s.scene);
  std::vector<ChainResult> results(size_t(n), ChainResult{});
  StartGate gate(n);
  std::vector<std::thread> threads;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i)
    threads.emplace_back([&, i] {
      results[size_t(i)] =
          run_chain(specs()[size_t(i) % specs().size()],
                    test_root() / ("n" + std::to_string(n) + "-chain-" + std::to_string(i)), &gate);
    });
  for (std::thread &t : threads)
    t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // They ran at the same time: some instant lies inside every chain's run.
  auto last_start = results[0].started, first_end = results[0].ended;
  for (const ChainResult &r : results) {
    last_start = std::max(last_start, r.started);
    first_end = std::min(first_end, r.ended);
  }
  EXPECT_LT(last_start, first_end) << "the chains did not overlap in time";

  int frames = 0;
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("chain " + std::to_string(i) + " of " + std::to_string(n));
    const size_t spec = size_t(i) % specs().size();
    const ChainResult &alone = solo(spec);
    const ChainResult &r = results[size_t(i)];
    ASSERT_EQ(alone.error, "");
    ASSERT_EQ(r.error, "");
    ASSERT_GT(alone.n_frames, 50);
    ASSERT_NE(alone.json.find("\"mode\""), std::string::npos) << "nothing decoded alone";
    EXPECT_EQ(r.n_frames, alone.n_frames);
    EXPECT_TRUE(r.frames == alone.frames) << first_difference(alone.frames, r.frames);
    EXPECT_TRUE(r.json == alone.json) << first_difference(alone.json, r.json);
    EXPECT_TRUE(r.offline == alone.offline) << first_difference(alone.offline, r.offline);
    frames += r.n_frames;
  }
  std::printf("%d chains at once: %d frames in %.1f s, each chain's outputs identical to its "
              "run alone\n",
              n, frames, wall);
}

} // namespace

// Eight cameras: eight chains at once, the first chains of the process.
TEST(Concurrency, EightChainsAtOnceMatchEachChainAlone)
{
  REQUIRE_MOCAP();
  run_concurrently(8);
}

TEST(Concurrency, TwoChainsAtOnceMatchEachChainAlone)
{
  REQUIRE_MOCAP();
  run_concurrently(2);
}
