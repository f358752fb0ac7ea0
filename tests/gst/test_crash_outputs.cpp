// SPDX-License-Identifier: LGPL-2.1-or-later
// Outputs survive a crash (issue 15): gst-launch-1.0 runs the whole chain on a rendered scene in
// real time and is killed with SIGKILL mid-stream. What it leaves: a JSON Lines file of whole
// lines, each valid JSON, frames consecutive from 0; no offline file and no BVH file under their
// final names (the offline one only under its temporary name). The same pipeline run to its end
// leaves every output under its final name and no temporary file.
#include "../common/test_data.hpp"
#include <glib.h>
#include <gtest/gtest.h>
#include <locomotion/bvh.hpp>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_writer.hpp>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// The chain writing all three outputs into dir; sync=true paces it at the scene's 25 fps. On a
// slow machine (sanitizers) frames then reach the sink late, and bgsub would answer QoS by
// dropping some: qos=false analyses every frame, whose lines are checked one by one.
std::vector<std::string> chain(const fs::path &scene, const fs::path &dir)
{
  return {"gst-launch-1.0",
          "filesrc",
          "location=" + (scene / "video.avi").string(),
          "!",
          "decodebin",
          "!",
          "videoconvert",
          "!",
          "bgsub",
          "qos=false",
          "!",
          "humantrack",
          "camera=" + (scene / "camera.yml").string(),
          "!",
          "motionflow",
          "!",
          "locomotiondecode",
          "json-location=" + (dir / "states.jsonl").string(),
          "offline-json-location=" + (dir / "offline.jsonl").string(),
          "bvh-location=" + (dir / "track-%u.bvh").string(),
          "!",
          "fakesink",
          "sync=true"};
}

GPid start(const std::vector<std::string> &argv)
{
  std::vector<char *> args;
  for (const std::string &a : argv)
    args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  GPid pid = 0;
  GError *error = nullptr;
  const gboolean ok = g_spawn_async(
      nullptr, args.data(), nullptr,
      GSpawnFlags(G_SPAWN_SEARCH_PATH | G_SPAWN_DO_NOT_REAP_CHILD | G_SPAWN_STDOUT_TO_DEV_NULL),
      nullptr, nullptr, &pid, &error);
  EXPECT_TRUE(ok) << (error ? error->message : "");
  g_clear_error(&error);
  return ok ? pid : 0;
}

std::string read_all(const fs::path &file)
{
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t count_lines(const fs::path &file)
{
  const std::string text = read_all(file);
  return size_t(std::count(text.begin(), text.end(), '\n'));
}

// The file's lines, each checked to be whole and valid JSON with consecutive frames from 0.
void expect_whole_lines(const fs::path &file, size_t at_least)
{
  const std::string text = read_all(file);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the last line is cut short";
  std::istringstream in(text);
  std::string line;
  long expected = 0;
  size_t n = 0;
  while (std::getline(in, line)) {
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(line)) << "line " << n + 1 << ": " << line;
    ASSERT_TRUE(j.contains("frame")) << line;
    EXPECT_EQ(j["frame"].get<long>(), expected) << "line " << n + 1;
    expected = j["frame"].get<long>() + 1;
    ++n;
  }
  EXPECT_GE(n, at_least);
}

std::vector<std::string> names_in(const fs::path &dir)
{
  std::vector<std::string> names;
  for (const fs::directory_entry &e : fs::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

bool has(const std::vector<std::string> &names, const std::string &prefix,
         const std::string &suffix = "")
{
  return std::any_of(names.begin(), names.end(), [&](const std::string &n) {
    return n.rfind(prefix, 0) == 0 && n.size() >= suffix.size() &&
           n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
  });
}

std::string joined(const std::vector<std::string> &names)
{
  std::string s;
  for (const std::string &n : names)
    s += n + " ";
  return s;
}

} // namespace

TEST(CrashOutputs, KilledMidStreamLeavesWholeLinesAndNoHalfWrittenFile)
{
  REQUIRE_MOCAP();
  const fs::path root = fs::path(env("LOCOMOTION_BUILD_DIR")) / "tests" / "crash-outputs";
  fs::remove_all(root);
  const fs::path scene = root / "scene", killed = root / "killed", finished = root / "finished";
  fs::create_directories(scene);
  fs::create_directories(killed);
  fs::create_directories(finished);
  // 7 s at 25 fps: walk, stand, run.
  locomotion::render_scene(
      locomotion::load_scene(env("LOCOMOTION_SOURCE_DIR") + "/tests/scenes/walk_stand_run.json"),
      scene.string());

  // Killed soon after 40 frames are out (about 2 s into the 7 s), with the stream going on.
  const GPid pid = start(chain(scene, killed));
  ASSERT_NE(pid, 0);
  const fs::path json = killed / "states.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < deadline &&
         (!fs::exists(json) || count_lines(json) < 40))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // Not at once: somewhere between frames or in a write, as a crash would come.
  std::this_thread::sleep_for(std::chrono::milliseconds(55));
  int status = 0;
  const bool running = waitpid(pid, &status, WNOHANG) == 0;
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  waitpid(pid, &status, 0);
  g_spawn_close_pid(pid);
  ASSERT_TRUE(running) << "the pipeline ended before it could be killed";
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  expect_whole_lines(json, 40);
  const std::vector<std::string> left = names_in(killed);
  EXPECT_FALSE(fs::exists(killed / "offline.jsonl")) << joined(left);
  EXPECT_FALSE(has(left, "track-", ".bvh")) << joined(left);
  EXPECT_TRUE(has(left, "offline.jsonl.partial-"))
      << "written under a temporary name: " << joined(left);

  // Run to the end, the same chain leaves every output complete and nothing temporary.
  std::vector<std::string> argv = chain(scene, finished);
  argv.back() = "sync=false";
  gchar *err = nullptr;
  gint exit_status = -1;
  std::vector<char *> args;
  for (const std::string &a : argv)
    args.push_back(const_cast<char *>(a.c_str()));
  args.push_back(nullptr);
  ASSERT_TRUE(g_spawn_sync(nullptr, args.data(), nullptr,
                           GSpawnFlags(G_SPAWN_SEARCH_PATH | G_SPAWN_STDOUT_TO_DEV_NULL), nullptr,
                           nullptr, nullptr, &err, &exit_status, nullptr));
  EXPECT_EQ(exit_status, 0) << (err ? err : "");
  g_free(err);
  const std::vector<std::string> done = names_in(finished);
  for (const std::string &n : done)
    EXPECT_EQ(n.find(".partial-"), std::string::npos) << "left behind: " << n;
  expect_whole_lines(finished / "states.jsonl", 175);
  expect_whole_lines(finished / "offline.jsonl", 100);
  ASSERT_TRUE(has(done, "track-", ".bvh")) << joined(done);
  for (const std::string &n : done)
    if (n.rfind("track-", 0) == 0) {
      const locomotion::BvhClip clip = locomotion::read_bvh((finished / n).string());
      EXPECT_GT(clip.frame_count(), 0) << n;
    }
}
