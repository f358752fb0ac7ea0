// SPDX-License-Identifier: LGPL-2.1-or-later
// Motion templates (paper Sec. 2.2): speed of MotionTemplates::match per person-frame, and the
// experiment that chose TemplateParams' default distance and ε.
//
// Usage:
//   locomotion-template-bench [--model MODEL.json]
//       times match() for a person ~150 px tall at 640×480 against a block-matching field at
//       step 2, next to two baselines measured in the same run: FlowEstimator::compute on the
//       same region and projecting the 32 templates' joints once.
//   locomotion-template-bench [--model MODEL.json] --tune OUT_DIR SCENE.json...
//       renders each scene into OUT_DIR, measures flow (FlowEstimator defaults) inside each
//       person's true box on their true mask, places the templates at the true ground, heading,
//       height and speed, and prints for each distance variant and ε how often argmin D is in
//       the true mode and within ±1 phase of the true phase (walking/running frames).
//       Tune on bench/tuning/*.json and tests/scenes/walk_small.json only, never on
//       bench/scenes/* or the scenes a test scores.
// The model defaults to $LOCOMOTION_SOURCE_DIR/data/locomotion-model.json, else
// data/locomotion-model.json in the working directory.
#include <locomotion/camera.hpp>
#include <locomotion/flow.hpp>
#include <locomotion/model.hpp>
#include <locomotion/motion_template.hpp>
#include <locomotion/synth_frame.hpp>
#include <locomotion/synth_scene.hpp>
#include <locomotion/synth_truth.hpp>
#include <locomotion/synth_writer.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

using namespace locomotion;
namespace fs = std::filesystem;

namespace
{

// Process CPU time, not wall time: the machine is shared, and a busy neighbour should not
// change the figures (the ratios against the baselines stay meaningful either way).
struct Clock {
  using time_point = std::clock_t;
  static time_point now() { return std::clock(); }
};

// One person in one frame: the observed flow and the truth to place and score the templates.
struct Observation {
  FlowField field;
  TemplatePlacement place;
  Mode mode = Mode::Walk;
  int phase = 0;
};

std::string default_model()
{
  const char *source = std::getenv("LOCOMOTION_SOURCE_DIR");
  return source ? (fs::path(source) / "data" / "locomotion-model.json").string()
                : std::string("data/locomotion-model.json");
}

TemplatePlacement placement_of(const TruthTrack &t)
{
  TemplatePlacement p;
  p.ground = t.ground;
  p.velocity = t.speed * Eigen::Vector2d(std::cos(t.heading), std::sin(t.heading));
  p.heading = t.heading;
  p.height = t.height;
  return p;
}

// Renders a scene and measures every walking/running person's flow from frame 1 on.
std::vector<Observation> observe(const std::string &scene_path, const fs::path &out_dir)
{
  const Scene scene = load_scene(scene_path);
  RenderOptions options;
  options.masks = true;
  const RenderReport report = render_scene(scene, out_dir.string(), options);
  const std::vector<TruthFrame> truth = read_truth(report.truth);
  cv::VideoCapture video(report.video, cv::CAP_OPENCV_MJPEG);
  if (!video.isOpened())
    throw std::runtime_error("cannot read back " + report.video);
  FlowEstimator flow;
  std::vector<Observation> seen;
  cv::Mat frame, gray, prev;
  for (size_t i = 0; i < truth.size() && video.read(frame); ++i) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    const cv::Mat labels = cv::imread((out_dir / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
    if (labels.empty())
      throw std::runtime_error("missing mask " + (out_dir / "masks" / name).string());
    if (!prev.empty())
      for (const TruthTrack &t : truth[i].tracks) {
        if (t.mode == Mode::Stand || t.visible < 0.5 || t.bbox.area() == 0)
          continue;
        Observation o;
        const cv::Mat mask = (labels == t.id);
        flow.compute(prev, gray, t.bbox, o.field, mask);
        o.place = placement_of(t);
        o.mode = t.mode;
        o.phase = t.phase;
        seen.push_back(std::move(o));
      }
    gray.copyTo(prev);
  }
  return seen;
}

// Fractions of observations whose best template is in the true mode, and within ±1 phase (also
// per true mode), and exactly right.
struct Score {
  double mode = 0, near = 0, exact = 0, walk_near = 0, run_near = 0;
};

Score score(const LocomotionModel &model, const Camera &camera, double fps,
            const TemplateParams &params, const std::vector<Observation> &seen)
{
  MotionTemplates templates(model, fps, params);
  int mode_ok = 0, near = 0, exact = 0;
  int per_mode[2] = {0, 0}, per_mode_near[2] = {0, 0};
  for (const Observation &o : seen) {
    ++per_mode[int(o.mode)];
    const int best = templates.match(camera, o.place, o.field).best();
    if (best < 0 || mode_of(best) != o.mode)
      continue;
    ++mode_ok;
    const int d = std::abs(phase_of(best) - o.phase);
    const int circular = std::min(d, kPhases - d);
    near += circular <= 1;
    per_mode_near[int(o.mode)] += circular <= 1;
    exact += circular == 0;
  }
  const double n = double(std::max<size_t>(1, seen.size()));
  auto fraction = [](int k, int of) { return of > 0 ? double(k) / of : std::nan(""); };
  return {mode_ok / n, near / n, exact / n, fraction(per_mode_near[0], per_mode[0]),
          fraction(per_mode_near[1], per_mode[1])};
}

int tune(const LocomotionModel &model, const fs::path &out_dir,
         const std::vector<std::string> &scenes)
{
  std::printf("%-16s %-8s %5s %6s %6s %6s %6s %7s %7s\n", "scene", "distance", "eps", "frames",
              "mode", "±1", "exact", "walk±1", "run±1");
  for (const std::string &path : scenes) {
    const std::string name = fs::path(path).stem().string();
    const std::vector<Observation> seen = observe(path, out_dir / name);
    const Scene scene = load_scene(path);
    for (TemplateDistance d : {TemplateDistance::Paper, TemplateDistance::Bounded})
      for (double eps : {0.1, 0.25, 0.5, 1.0, 2.0}) {
        TemplateParams params;
        params.distance = d;
        params.min_flow_px = eps;
        const Score s = score(model, scene.camera, scene.fps, params, seen);
        std::printf("%-16s %-8s %5.2f %6zu %6.3f %6.3f %6.3f %7.3f %7.3f\n", name.c_str(),
                    d == TemplateDistance::Paper ? "paper" : "bounded", eps, seen.size(), s.mode,
                    s.near, s.exact, s.walk_near, s.run_near);
      }
  }
  return 0;
}

// A person ~150 px tall walking across a 640×480 view, 6 m from the camera.
const char *const kSpeedScene = R"({
  "camera": {"focal_length_px": 600, "camera_height_m": 3.5, "tilt_deg": 15},
  "resolution": [640, 480], "fps": 25, "duration": 2.0, "seed": 3,
  "people": [{"id": 1, "height": 1.75, "start": [-1.0, 6.0], "heading_deg": 10,
              "segments": [{"mode": "walk", "duration": 2.0}]}]
})";

double micros_since(Clock::time_point start, int reps)
{
  return 1e6 * double(Clock::now() - start) / CLOCKS_PER_SEC / reps;
}

int speed(const LocomotionModel &model)
{
  const Scene scene = parse_scene(kSpeedScene, ".", "template-bench speed scene");
  const SceneRenderer renderer(scene);
  // Person-frames 1..frames-1, each with its flow measured as motionflow does (the baseline).
  std::vector<FlowField> fields;
  std::vector<TruthTrack> truth;
  FlowEstimator flow;
  cv::Mat prev, cur;
  double flow_us = 0;
  for (int i = 0; i < renderer.frame_count(); ++i) {
    const RenderedFrame f = renderer.render(i);
    cv::cvtColor(f.bgr, cur, cv::COLOR_BGR2GRAY);
    if (i > 0 && !f.truth.tracks.empty()) {
      const TruthTrack &t = f.truth.tracks[0];
      const cv::Mat mask = f.labels == t.id;
      fields.emplace_back();
      const auto start = Clock::now();
      flow.compute(prev, cur, t.bbox, fields.back(), mask);
      flow_us += micros_since(start, 1);
      truth.push_back(t);
    }
    cur.copyTo(prev);
  }
  if (fields.empty())
    throw std::runtime_error("the speed scene shows nobody");
  const int n = int(fields.size());
  flow_us /= n;

  // Projecting every template's joints at both frames once: the least any renderer must do.
  const TemplatePlacement first = placement_of(truth[0]);
  std::vector<Eigen::Vector3d> joints;
  for (int s = 0; s < kCycleStates; ++s)
    for (int k = 0; k < 2; ++k) {
      const Pose p = place_pose(model.pose(mode_of(s), (phase_of(s) + 0.5 - k) / kPhases, 1.75),
                                first.ground, first.heading);
      joints.insert(joints.end(), p.joints.begin(), p.joints.end());
    }
  std::vector<cv::Point2d> pixels;
  const int project_reps = 2000;
  auto start = Clock::now();
  for (int i = 0; i < project_reps; ++i)
    scene.camera.project(joints, pixels);
  const double project_us = micros_since(start, project_reps);

  MotionTemplates templates(model, scene.fps);
  int samples = 0, near = 0;
  for (int i = 0; i < n; ++i) {
    const TemplateMatch &m =
        templates.match(scene.camera, placement_of(truth[size_t(i)]), fields[size_t(i)]);
    samples += m.samples;
    const int best = m.best(), d = std::abs(phase_of(best) - truth[size_t(i)].phase);
    near += best >= 0 && mode_of(best) == Mode::Walk && std::min(d, kPhases - d) <= 1;
  }
  const int reps = 20;
  start = Clock::now();
  for (int r = 0; r < reps; ++r)
    for (int i = 0; i < n; ++i)
      templates.match(scene.camera, placement_of(truth[size_t(i)]), fields[size_t(i)]);
  const double match_us = micros_since(start, reps * n);

  const TruthTrack &mid = truth[size_t(n / 2)];
  std::printf("%d person-frames at 640x480, person %d px tall (box %dx%d), flow step %d, "
              "%d samples per legs' box on average\n",
              n, mid.bbox.height, mid.bbox.width, mid.bbox.height, fields[0].step, samples / n);
  std::printf("match()                        %9.1f us per person-frame (target <= 1000)\n",
              match_us);
  std::printf("FlowEstimator::compute         %9.1f us  (match / flow    = %.3f)\n", flow_us,
              match_us / flow_us);
  std::printf("project 32x2 templates' joints %9.1f us  (match / project = %.1f)\n", project_us,
              match_us / project_us);
  std::printf("best template within +-1 phase of the truth in %d of %d frames\n", near, n);
  return 0;
}

} // namespace

int main(int argc, char **argv)
{
  try {
    std::string model_path = default_model();
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() >= 2 && args[0] == "--model") {
      model_path = args[1];
      args.erase(args.begin(), args.begin() + 2);
    }
    const bool tuning = !args.empty() && args[0] == "--tune" && args.size() >= 3;
    if (!args.empty() && !tuning) {
      std::fprintf(stderr,
                   "usage: %s [--model MODEL.json] [--tune OUT_DIR SCENE.json...]\n"
                   "  without --tune: time MotionTemplates::match per person-frame\n",
                   argv[0]);
      return 2;
    }
    const LocomotionModel model = LocomotionModel::load(model_path);
    if (!tuning)
      return speed(model);
    return tune(model, args[1], std::vector<std::string>(args.begin() + 2, args.end()));
  } catch (const std::exception &e) {
    std::fprintf(stderr, "locomotion-template-bench: %s\n", e.what());
    return 1;
  }
}
