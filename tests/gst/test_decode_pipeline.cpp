// The whole chain with real gst-launch-1.0 on a rendered walk → stand → run scene: modes and
// phases against the scene's truth, the bus messages, the JSON Lines and BVH outputs.
#include <glib.h>
#include <gtest/gtest.h>
#include <locomotion/bvh.hpp>
#include <locomotion/decode_metrics.hpp>
#include <locomotion/skeleton.hpp>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_truth.hpp>
#include <locomotion/synth_writer.hpp>

#include <cstdlib>
#include <filesystem>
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

} // namespace

// Walk 3 s, stand 2 s, run 2 s (tests/scenes/walk_stand_run.json; not used to choose any
// parameter): the chain says walk, stand and run in that order with phases advancing, posts the
// mode changes, and writes every frame to JSON Lines and the motion to a readable BVH file.
TEST(DecodePipeline, WalkStandRunIsRecognised)
{
  const std::string shared = env("LOCOMOTION_SHARED_DIR");
  if (shared.empty() || !fs::exists(shared + "/mocap/cmu"))
    GTEST_SKIP() << "../shared/mocap is not there: the scene cannot be rendered";
  const fs::path dir = fs::path(env("LOCOMOTION_BUILD_DIR")) / "tests" / "decode-walk-stand-run";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const locomotion::Scene scene =
      locomotion::load_scene(env("LOCOMOTION_SOURCE_DIR") + "/tests/scenes/walk_stand_run.json");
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
  // Measured: 102 frames scored, mode accuracy 0.716 streaming and 0.725 offline, phases within
  // ±1 0.848 streaming and 0.851 offline smoothed. Modes are late here: on this small 320×240 view
  // the tracker loses the feet when the person stops and keeps them walking away for half a
  // second, and takes as long to see the run start (README, "Accuracy").
  EXPECT_GT(s.scored, int(truth.size()) / 2) << "the person is decoded most of the time";
  EXPECT_GE(s.mode_accuracy, 0.6);
  EXPECT_GE(s.phase.within1, 0.7);
  EXPECT_GE(off.mode_accuracy, 0.6);
  EXPECT_GE(off.phase.within1, 0.75);
  for (int m = 0; m < 3; ++m)
    EXPECT_GT(s.confusion[size_t(m)][size_t(m)], 0) << "mode " << m << " recognised somewhere";

  // While the person walks and is decoded as walking, the phase moves forward: the mean step
  // per frame is positive and near the model's 16 / (1.078 s × 25 fps) = 0.59 phases.
  double steps = 0;
  int pairs = 0;
  for (size_t i = 1; i < decoded.size(); ++i) {
    if (decoded[i].tracks.empty() || decoded[i - 1].tracks.empty())
      continue;
    const locomotion::TruthTrack &a = decoded[i - 1].tracks[0], &b = decoded[i].tracks[0];
    if (a.id != b.id || a.mode != locomotion::Mode::Walk || b.mode != locomotion::Mode::Walk ||
        truth[i].tracks.empty() || truth[i].tracks[0].mode != locomotion::Mode::Walk)
      continue;
    const int step = ((b.phase - a.phase) % 16 + 16 + 8) % 16 - 8; // in [-8, 8)
    steps += step;
    ++pairs;
  }
  ASSERT_GT(pairs, 15);
  std::printf("walking: mean phase step %.3f per frame over %d frames\n", steps / pairs, pairs);
  EXPECT_GT(steps / pairs, 0.3);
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
