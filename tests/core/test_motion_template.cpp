// SPDX-License-Identifier: LGPL-2.1-or-later
// Motion templates and template distance (paper Sec. 2.2, Equ. 1 and 2): limb motion against
// hand-computed flows, the distance's edge cases, rendered templates against the projected joint
// motion, and template matching on rendered scenes against their ground truth.
#include "locomotion/motion_template.hpp"
#include "../common/test_data.hpp"
#include "locomotion/flow.hpp"
#include "locomotion/synth_scene.hpp"
#include "locomotion/synth_truth.hpp"
#include "locomotion/synth_writer.hpp"

#include "../common/test_model.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <new>
#include <string>

#include <unistd.h>

// Every allocation of this test program is counted, so a test can show that match() allocates
// nothing once its buffers have grown.
static std::atomic<long> g_allocations{0};

void *operator new(std::size_t size)
{
  ++g_allocations;
  if (void *p = std::malloc(size ? size : 1))
    return p;
  throw std::bad_alloc();
}
void operator delete(void *p) noexcept
{
  std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
  std::free(p);
}

using namespace locomotion;
namespace fs = std::filesystem;

namespace
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void expect_point(cv::Point2d got, cv::Point2d want, double tol, const char *what)
{
  EXPECT_NEAR(got.x, want.x, tol) << what;
  EXPECT_NEAR(got.y, want.y, tol) << what;
}

using loco_test_model::test_camera;

// Walking along +X across the view, 8 m in front of the camera (the right side is nearer).
TemplatePlacement test_placement()
{
  TemplatePlacement p;
  p.ground = Eigen::Vector2d(0.3, 8.0);
  p.velocity = Eigen::Vector2d(1.3, 0.0);
  p.heading = 0;
  p.height = 1.75;
  return p;
}

cv::Point2d px(const Camera &cam, const Eigen::Vector3d &w)
{
  return cam.project(w);
}

} // namespace

TEST(LimbMotion, PureTranslationMovesEveryPixelAlike)
{
  const cv::Point2d a0(0, 0), b0(10, 0), a1(3, 4), b1(13, 4);
  for (cv::Point2d p : {cv::Point2d(3, 4), cv::Point2d(8, 5), cv::Point2d(20, -7)})
    expect_point(limb_motion(a0, b0, a1, b1, p), {3, 4}, 1e-12, "translation");
}

TEST(LimbMotion, QuarterTurnAboutA)
{
  // A stays at the origin, B turns from +x to +y: P_{t-1} = R(-90°) P_t = (y, -x).
  const cv::Point2d a(0, 0), b0(10, 0), b1(0, 10);
  expect_point(limb_motion(a, b0, a, b1, {0, 5}), {-5, 5}, 1e-12, "(0, 5) came from (5, 0)");
  expect_point(limb_motion(a, b0, a, b1, {-2, 5}), {-7, 3}, 1e-12, "(-2, 5) came from (5, 2)");
  expect_point(limb_motion(a, b0, a, b1, {0, 0}), {0, 0}, 1e-12, "the pivot does not move");
}

TEST(LimbMotion, StretchByTwoAlongTheLimbOnly)
{
  const cv::Point2d a(0, 0), b0(10, 0), b1(20, 0);
  // (10, 3) came from (5, 3): along the limb halved, across it kept.
  expect_point(limb_motion(a, b0, a, b1, {10, 3}), {5, 0}, 1e-12, "stretch");
  expect_point(limb_motion(a, b0, a, b1, {20, 0}), {10, 0}, 1e-12, "B's own motion");
}

TEST(LimbMotion, TranslationRotationAndStretchTogether)
{
  // A moves by (5, 5), the limb turns by +90° and doubles: (10, 2) → (15, 7) → (3, 15) → (3, 25).
  const cv::Point2d a0(0, 0), b0(10, 0), a1(5, 5), b1(5, 25);
  expect_point(limb_motion(a0, b0, a1, b1, {3, 25}), {-7, 23}, 1e-12, "combined");
  expect_point(limb_motion(a0, b0, a1, b1, {5, 15}), {0, 15}, 1e-12, "midpoint from (5, 0)");
  // The ends move exactly as the joints do.
  expect_point(limb_motion(a0, b0, a1, b1, b1), b1 - b0, 1e-12, "B");
  expect_point(limb_motion(a0, b0, a1, b1, a1), a1 - a0, 1e-12, "A");
}

TEST(LimbMotion, ZeroLengthLimbOnlyTranslates)
{
  expect_point(limb_motion({1, 1}, {1, 1}, {2, 3}, {4, 3}, {7, 7}), {1, 2}, 1e-12, "degenerate");
}

TEST(FlowDifference, PaperVariantEdgeCases)
{
  TemplateParams p;
  p.distance = TemplateDistance::Paper;
  p.min_flow_px = 0.5;
  EXPECT_DOUBLE_EQ(flow_difference({0, 0}, {0, 0}, p), 0.0);
  EXPECT_DOUBLE_EQ(flow_difference({2, 1}, {2, 1}, p), 0.0);
  // One zero and the other above ε: exactly 1, whichever it is.
  EXPECT_DOUBLE_EQ(flow_difference({0, 0}, {3, 4}, p), 1.0);
  EXPECT_DOUBLE_EQ(flow_difference({3, 4}, {0, 0}, p), 1.0);
  // Both above ε: the paper's |v - m| / (|v||m|) times ε. (3, 0) vs (0, 4): 5 / 12.
  EXPECT_DOUBLE_EQ(flow_difference({3, 0}, {0, 4}, p), 0.5 * 5.0 / 12.0);
  // Opposite: 2|v| / |v|² · ε.
  EXPECT_DOUBLE_EQ(flow_difference({2, 0}, {-2, 0}, p), 0.5 * 4.0 / 4.0);
  // Both below ε: |v - m| / ε, at most 2.
  EXPECT_DOUBLE_EQ(flow_difference({0.25, 0}, {-0.25, 0}, p), 1.0);
  EXPECT_LE(flow_difference({0.5, 0}, {-0.5, 0}, p), 2.0);
}

TEST(FlowDifference, BoundedVariantEdgeCases)
{
  TemplateParams p;
  p.distance = TemplateDistance::Bounded;
  p.min_flow_px = 0.5;
  EXPECT_DOUBLE_EQ(flow_difference({0, 0}, {0, 0}, p), 0.0);
  EXPECT_DOUBLE_EQ(flow_difference({-1, 4}, {-1, 4}, p), 0.0);
  EXPECT_DOUBLE_EQ(flow_difference({0, 0}, {3, 4}, p), 5.0 / 5.5);
  EXPECT_DOUBLE_EQ(flow_difference({3, 4}, {0, 0}, p), 5.0 / 5.5);
  EXPECT_DOUBLE_EQ(flow_difference({2, 0}, {-2, 0}, p), 4.0 / 4.5);
  // Large opposite motions approach 1 and never reach it.
  EXPECT_LT(flow_difference({1e6, 0}, {-1e6, 0}, p), 1.0);
  EXPECT_GT(flow_difference({1e6, 0}, {-1e6, 0}, p), 0.999);
}

TEST(FlowDifference, RejectsNonPositiveEpsilon)
{
  TemplateParams p;
  p.min_flow_px = 0;
  EXPECT_THROW(flow_difference({1, 0}, {0, 1}, p), std::invalid_argument);
  p.min_flow_px = kNaN;
  EXPECT_THROW(flow_difference({1, 0}, {0, 1}, p), std::invalid_argument);
}

TEST(PlacePose, RotatesAboutZAndMovesToGround)
{
  Pose body;
  body[Joint::LToe] = Eigen::Vector3d(0.2, 0.1, 0.05);
  const Pose w = place_pose(body, Eigen::Vector2d(3, 4), M_PI / 2);
  // Forward (x) becomes +Y, left (y) becomes -X; heights stay.
  EXPECT_NEAR(w[Joint::LToe].x(), 3 - 0.1, 1e-12);
  EXPECT_NEAR(w[Joint::LToe].y(), 4 + 0.2, 1e-12);
  EXPECT_NEAR(w[Joint::LToe].z(), 0.05, 1e-12);
  EXPECT_NEAR(w[Joint::Hips].x(), 3, 1e-12);
}

TEST(MotionTemplates, RenderedFlowFollowsTheProjectedJoints)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  const double fps = 25;
  MotionTemplates templates(model, fps);
  const TemplatePlacement place = test_placement();
  const int state = 4; // W5
  const double phi = (4 + 0.5) / kPhases;
  const double phi_prev = phi - 1.0 / (model.cycle_duration(Mode::Walk) * fps);
  const Pose now = place_pose(model.pose(Mode::Walk, phi, place.height), place.ground, 0);
  const Pose before = place_pose(model.pose(Mode::Walk, phi_prev, place.height),
                                 place.ground - place.velocity / fps, 0);
  const cv::Rect region(0, 0, 640, 480);
  FlowField out;
  templates.render(cam, place, state, region, 1, out);
  ASSERT_EQ(out.cols, 640);
  ASSERT_EQ(out.rows, 480);

  // On the nearer (right) shank's axis a pixel at fraction λ from knee to ankle moves as
  // (1 - λ) ΔKnee + λ ΔAnkle; off the axis by d px the limb's turn adds about d·θ.
  const cv::Point2d k1 = px(cam, now[Joint::RKnee]), a1 = px(cam, now[Joint::RAnkle]);
  const cv::Point2d dk = k1 - px(cam, before[Joint::RKnee]);
  const cv::Point2d da = a1 - px(cam, before[Joint::RAnkle]);
  ASSERT_GT(cv::norm(da - dk), 0.3) << "the shank should turn between the frames";
  for (double lambda : {0.15, 0.5, 0.85}) {
    const cv::Point2d p = k1 + lambda * (a1 - k1);
    const cv::Point ip(int(std::lround(p.x)), int(std::lround(p.y)));
    const size_t i = size_t(ip.y) * size_t(out.cols) + size_t(ip.x);
    ASSERT_TRUE(out.valid[i]) << "shank pixel at λ = " << lambda;
    const cv::Point2d q(ip);
    const double l = (q - k1).dot(a1 - k1) / (a1 - k1).dot(a1 - k1);
    const cv::Point2d want = (1 - l) * dk + l * da;
    EXPECT_NEAR(out.vectors[i].x, want.x, 0.1) << "λ = " << lambda;
    EXPECT_NEAR(out.vectors[i].y, want.y, 0.1) << "λ = " << lambda;
    // The whole body moves forward (+X, image right) by about 1.3 m / 25 at 8 m: ~4 px.
  }
  // Far from the body nothing is drawn.
  const cv::Point2d hips = px(cam, now[Joint::Hips]);
  for (cv::Point far :
       {cv::Point(5, 5), cv::Point(635, 475), cv::Point(int(hips.x) + 150, int(hips.y))})
    EXPECT_FALSE(out.valid[size_t(far.y) * size_t(out.cols) + size_t(far.x)]) << far;
  // Invalid samples carry no vector.
  EXPECT_EQ(out.vectors[5 * 640 + 5], cv::Point2f(0, 0));
}

TEST(MotionTemplates, FeetAlignmentShiftsTheWholeTemplate)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  TemplatePlacement place = test_placement();
  const cv::Rect region(200, 150, 240, 260);
  FlowField plain, shifted;
  templates.render(cam, place, 20, region, 2, plain);
  place.foot_px =
      cam.project(Eigen::Vector3d(place.ground.x(), place.ground.y(), 0)) + cv::Point2d(10, -6);
  templates.render(cam, place, 20, region + cv::Point(10, -6), 2, shifted);
  ASSERT_GT(plain.count_valid(), 100);
  EXPECT_EQ(plain.valid, shifted.valid);
  for (size_t i = 0; i < plain.vectors.size(); ++i)
    ASSERT_LT(cv::norm(plain.vectors[i] - shifted.vectors[i]), 1e-3) << i;
}

TEST(MotionTemplates, MatchOfARenderedTemplateFindsIt)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  const TemplatePlacement place = test_placement();
  for (TemplateDistance kind :
       {TemplateDistance::Paper, TemplateDistance::Bounded, TemplateDistance::Ratio}) {
    TemplateParams params;
    params.distance = kind;
    MotionTemplates templates(model, 25, params);
    for (int state : {3, 11, 20, 30}) {
      FlowField observed;
      templates.render(cam, place, state, cv::Rect(180, 120, 260, 300), 2, observed);
      const TemplateMatch &m = templates.match(cam, place, observed);
      EXPECT_GT(m.samples, 200);
      // The observed field is the template itself: valid exactly where it has limbs.
      EXPECT_EQ(m.valid_samples, m.counted[size_t(state)]);
      EXPECT_LT(m.valid_samples, m.samples);
      EXPECT_GT(m.legs_box.area(), 0);
      EXPECT_NEAR(m.distance[size_t(state)], 0.0, 1e-9) << "state " << state;
      EXPECT_EQ(m.best(), state);
      for (int s = 0; s < 2 * kPhases; ++s) {
        if (s != state) {
          EXPECT_GT(m.distance[size_t(s)], 1e-3) << "state " << s << " vs " << state;
        }
      }
    }
  }
}

// The feet alignment search finds a template whose image is two grid steps off along the
// heading (a tracker lagging 6 cm behind the body), and without the search that template is
// worse than where it sits.
TEST(MotionTemplates, AlignmentSearchFindsAShiftedPerson)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  const TemplatePlacement place = test_placement();
  TemplateParams params;
  MotionTemplates templates(model, 25, params);
  FlowField rendered;
  templates.render(cam, place, 5, cv::Rect(180, 120, 260, 300), 2, rendered);
  // The same field moved right by 4 px (two samples): the person is ahead of the placement.
  FlowField observed = rendered;
  observed.region.x += 4;
  const TemplateMatch &found = templates.match(cam, place, observed);
  EXPECT_EQ(found.best(), 5);
  EXPECT_NEAR(found.distance[5], 0.0, 1e-9);
  EXPECT_EQ(found.offset, cv::Point(4, 0));

  params.align_search_px = 0;
  MotionTemplates fixed(model, 25, params);
  const TemplateMatch &unaligned = fixed.match(cam, place, observed);
  EXPECT_EQ(unaligned.offset, cv::Point(0, 0));
  EXPECT_GT(unaligned.distance[5], 0.05);
}

// Ratio's share of one sample on its own is Bounded's term (the box-wide sum is exercised by
// MatchOfARenderedTemplateFindsIt and the decoder tests).
TEST(FlowDifference, RatioVariantEdgeCases)
{
  TemplateParams p;
  p.distance = TemplateDistance::Ratio;
  p.min_flow_px = 0.5;
  EXPECT_DOUBLE_EQ(flow_difference({0, 0}, {3, 4}, p), 5.0 / 5.5);
  EXPECT_DOUBLE_EQ(flow_difference({2, 0}, {2, 0}, p), 0.0);
  EXPECT_DOUBLE_EQ(flow_difference({0, 0}, {0, 0}, p), 0.0);
  EXPECT_DOUBLE_EQ(flow_difference({2, 0}, {-2, 0}, p), 4.0 / 4.5);
}

TEST(MotionTemplates, MatchAllocatesNothingAfterTheFirstCall)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  TemplatePlacement place = test_placement();
  FlowField observed;
  templates.render(cam, place, 7, cv::Rect(180, 120, 260, 300), 2, observed);
  templates.match(cam, place, observed);
  const long before = g_allocations.load();
  for (int i = 0; i < 10; ++i) {
    place.ground.x() += 0.02; // a person moving, a little farther each frame
    place.ground.y() += 0.01;
    place.heading += 0.01;
    templates.match(cam, place, observed);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // The counter does see allocations: rendering into a new field allocates it.
  FlowField fresh;
  templates.render(cam, place, 7, cv::Rect(180, 120, 260, 300), 2, fresh);
  EXPECT_GT(g_allocations.load() - before, 0);
}

TEST(MotionTemplates, NoObservedFieldGivesNoEvidence)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  FlowField empty; // a field that does not reach the person
  empty.region = cv::Rect(0, 0, 20, 20);
  empty.step = 2;
  empty.cols = empty.rows = 10;
  empty.vectors.assign(100, cv::Point2f(0, 0));
  empty.valid.assign(100, 0);
  const TemplateMatch &m = templates.match(cam, test_placement(), empty);
  EXPECT_EQ(m.samples, 0);
  EXPECT_EQ(m.valid_samples, 0);
  EXPECT_EQ(m.best(), -1);
  for (double d : m.distance)
    EXPECT_TRUE(std::isnan(d));
}

// A person walking towards the camera at 30° to the image x axis (not a tuning scene).
const char *const kApproachScene = R"({
  "camera": {"focal_length_px": 400, "camera_height_m": 3.0, "tilt_deg": 20},
  "resolution": [320, 240], "fps": 25, "duration": 2.4, "seed": 5,
  "degradations": {"noise_sigma": 1.0},
  "people": [{"id": 1, "height": 1.7, "start": [-1.5, 6.5], "heading_deg": -30,
              "segments": [{"mode": "walk", "duration": 2.4}]}]
})";

TEST(MotionTemplates, BestTemplateFollowsTheTruePhaseOfARenderedWalk)
{
  REQUIRE_MODEL(model);
  REQUIRE_MOCAP();
  const Scene scene = parse_scene(kApproachScene, ".", "approach scene");
  const fs::path out =
      fs::temp_directory_path() / ("motion-template-test-" + std::to_string(::getpid()));
  RenderOptions options;
  options.masks = true;
  const RenderReport report = render_scene(scene, out.string(), options);
  const std::vector<TruthFrame> truth = read_truth(report.truth);
  cv::VideoCapture video(report.video, cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(video.isOpened());

  // Observed flow as motionflow measures it (block matching on the person's mask), templates
  // placed where the truth says the person is.
  // Bounded (best at the argmin alone) and Ratio (the default, best in the decoder).
  TemplateParams bounded;
  bounded.distance = TemplateDistance::Bounded;
  MotionTemplates bounded_templates(model, scene.fps, bounded), ratio_templates(model, scene.fps);
  MotionTemplates *variants[2] = {&bounded_templates, &ratio_templates};
  FlowEstimator flow;
  FlowField field;
  cv::Mat frame, gray, prev;
  int frames = 0;
  int near[2] = {0, 0}, exact[2] = {0, 0};
  for (size_t i = 0; i < truth.size() && video.read(frame); ++i) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    const cv::Mat labels = cv::imread((out / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(labels.empty()) << name;
    if (!prev.empty() && !truth[i].tracks.empty()) {
      const TruthTrack &t = truth[i].tracks[0];
      ASSERT_EQ(t.mode, Mode::Walk);
      flow.compute(prev, gray, t.bbox, field, labels == t.id);
      TemplatePlacement place;
      place.ground = t.ground;
      place.velocity = t.speed * Eigen::Vector2d(std::cos(t.heading), std::sin(t.heading));
      place.heading = t.heading;
      place.height = t.height;
      // The tracker's foot point is the projection of its ground position.
      place.foot_px = scene.camera.project(Eigen::Vector3d(t.ground.x(), t.ground.y(), 0));
      ++frames;
      for (size_t k = 0; k < 2; ++k) {
        const int best = variants[k]->match(scene.camera, place, field).best();
        if (best >= 0 && mode_of(best) == Mode::Walk) {
          const int d = std::abs(phase_of(best) - t.phase);
          near[k] += std::min(d, kPhases - d) <= 1;
          exact[k] += d == 0;
        }
      }
    }
    gray.copyTo(prev);
  }
  fs::remove_all(out);
  ASSERT_GT(frames, 50);
  double near_fraction[2];
  for (int k = 0; k < 2; ++k) {
    near_fraction[k] = double(near[k]) / frames;
    std::printf("%s: walking frames %d, best template within ±1 phase %.3f, exact %.3f\n",
                k == 0 ? "bounded" : "ratio", frames, near_fraction[k], double(exact[k]) / frames);
  }
  // Measured 0.831 (bounded) and 0.729 (ratio, which weighs the swinging leg over the stance
  // leg and so tells neighbouring phases apart less well on its own; the HFSM does the rest).
  EXPECT_GE(near_fraction[0], 0.75);
  EXPECT_GE(near_fraction[1], 0.6);
}

// Walking straight at the camera, 9 m in front of it: the flow along the line of sight is small,
// the legs' silhouette is what changes.
TemplatePlacement toward_placement()
{
  TemplatePlacement p;
  p.ground = Eigen::Vector2d(0.2, 9.0);
  p.velocity = Eigen::Vector2d(0.0, -1.3);
  p.heading = -M_PI / 2;
  p.height = 1.75;
  return p;
}

// A field over the whole frame with no valid vector: match() then only projects the templates
// and finds the legs' box, which match_silhouette() works on.
FlowField empty_field(const Camera &cam)
{
  FlowField f;
  f.region = cv::Rect(cv::Point(0, 0), cam.image_size());
  f.step = 4;
  f.cols = (f.region.width + 3) / 4;
  f.rows = (f.region.height + 3) / 4;
  f.vectors.assign(size_t(f.cols) * size_t(f.rows), cv::Point2f(0, 0));
  f.valid.assign(f.vectors.size(), 0);
  return f;
}

// The silhouette of a walking state, rendered as a whole-frame foreground mask, is recognised:
// its own template fits exactly (distance 0) and best, walking toward the camera and across.
TEST(MotionTemplates, SilhouetteOfARenderedTemplateFindsIt)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  const FlowField none = empty_field(cam);
  for (const TemplatePlacement &place : {toward_placement(), test_placement()})
    for (int state : {0, 3, 8, 11, 20}) {
      ForegroundMask fg;
      templates.render_silhouette(cam, place, state, cv::Rect(cv::Point(0, 0), cam.image_size()),
                                  fg.mask);
      ASSERT_GT(cv::countNonZero(fg.mask), 100);
      templates.match(cam, place, none);
      const TemplateMatch &m = templates.match_silhouette(fg);
      EXPECT_GT(m.silhouette_samples, 200);
      EXPECT_NEAR(m.silhouette[size_t(state)], 0.0, 1e-9) << "state " << state;
      EXPECT_EQ(m.silhouette_offset, cv::Point(0, 0));
      for (int s = 0; s < kCycleStates; ++s)
        if (s != state && mode_of(s) == mode_of(state)) {
          EXPECT_GT(m.silhouette[size_t(s)], m.silhouette[size_t(state)]) << s << " vs " << state;
        }
    }
}

// Toward the camera the phases half a cycle apart (the other foot forward) are told apart: the
// silhouette of each walking phase is nearer its own template than the one 8 phases on, and a
// mask 4 px to the side of the placement (two samples of the silhouette grid, 2 px at this size)
// is found by the shift search.
TEST(MotionTemplates, SilhouetteTellsTheLegsApartTowardTheCamera)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  const TemplatePlacement place = toward_placement();
  const FlowField none = empty_field(cam);
  for (int phase = 0; phase < kPhases; ++phase) {
    ForegroundMask fg;
    templates.render_silhouette(cam, place, phase, cv::Rect(cv::Point(0, 0), cam.image_size()),
                                fg.mask);
    cv::Mat shifted = cv::Mat::zeros(fg.mask.size(), CV_8UC1);
    fg.mask(cv::Rect(0, 0, fg.mask.cols - 4, fg.mask.rows))
        .copyTo(shifted(cv::Rect(4, 0, fg.mask.cols - 4, fg.mask.rows)));
    fg.mask = shifted;
    templates.match(cam, place, none);
    const TemplateMatch &m = templates.match_silhouette(fg);
    EXPECT_EQ(m.silhouette_offset, cv::Point(4, 0)) << "phase " << phase;
    EXPECT_NEAR(m.silhouette[size_t(phase)], 0.0, 1e-9) << "phase " << phase;
    const int other = (phase + kPhases / 2) % kPhases;
    EXPECT_GT(m.silhouette[size_t(other)], 0.05) << "phase " << phase << " vs " << other;
  }
}

// The silhouette of a rendered walk toward the camera (the generator's true masks, templates
// placed at the true position) picks the true phase: against the ground truth.
TEST(MotionTemplates, BestSilhouetteFollowsTheTruePhaseOfARenderedWalkTowardTheCamera)
{
  REQUIRE_MODEL(model);
  REQUIRE_MOCAP();
  const Scene scene = parse_scene(R"({
    "camera": {"focal_length_px": 500, "camera_height_m": 4.0, "tilt_deg": 22},
    "resolution": [320, 240], "fps": 25, "duration": 2.4, "seed": 8,
    "people": [{"id": 1, "height": 1.75, "start": [0.3, 11.0], "heading_deg": -90,
                "segments": [{"mode": "walk", "duration": 2.4}]}]
  })",
                                  ".", "toward scene");
  const fs::path out =
      fs::temp_directory_path() / ("silhouette-test-" + std::to_string(::getpid()));
  RenderOptions options;
  options.masks = true;
  const RenderReport report = render_scene(scene, out.string(), options);
  const std::vector<TruthFrame> truth = read_truth(report.truth);
  MotionTemplates templates(model, scene.fps);
  const FlowField none = empty_field(scene.camera);
  int frames = 0, within1 = 0, half = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].tracks.empty())
      continue;
    const TruthTrack &t = truth[i].tracks[0];
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i);
    const cv::Mat labels = cv::imread((out / "masks" / name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(labels.empty()) << name;
    ForegroundMask fg;
    fg.mask = labels == t.id;
    TemplatePlacement place;
    place.ground = t.ground;
    place.velocity = t.speed * Eigen::Vector2d(std::cos(t.heading), std::sin(t.heading));
    place.heading = t.heading;
    place.height = t.height;
    templates.match(scene.camera, place, none);
    const TemplateMatch &m = templates.match_silhouette(fg);
    int best = 0;
    for (int p = 1; p < kPhases; ++p)
      if (m.silhouette[size_t(p)] < m.silhouette[size_t(best)])
        best = p;
    const int d = std::abs(best - t.phase) % kPhases;
    const int e = std::min(d, kPhases - d);
    ++frames;
    within1 += e <= 1;
    half += e == kPhases / 2;
  }
  fs::remove_all(out);
  ASSERT_GT(frames, 50);
  std::printf("toward the camera: %d frames, best silhouette within ±1 phase %.3f, %d half a "
              "cycle off\n",
              frames, double(within1) / frames, half);
  EXPECT_GE(double(within1) / frames, 0.75);
  EXPECT_LE(half, frames / 20);
}

// Like match(), the silhouette allocates nothing once its buffers have grown.
TEST(MotionTemplates, SilhouetteAllocatesNothingAfterTheFirstCall)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  TemplatePlacement place = toward_placement();
  const FlowField none = empty_field(cam);
  ForegroundMask fg;
  templates.render_silhouette(cam, place, 6, cv::Rect(cv::Point(0, 0), cam.image_size()), fg.mask);
  templates.match(cam, place, none);
  templates.match_silhouette(fg);
  const long before = g_allocations.load();
  for (int i = 0; i < 10; ++i) {
    place.ground.y() -= 0.05; // coming nearer, a little larger each frame
    templates.match(cam, place, none);
    templates.match_silhouette(fg);
  }
  // Nearer, the legs' box grows: the buffers grow once or twice, then no more.
  const long grown = g_allocations.load();
  for (int i = 0; i < 10; ++i) {
    place.ground.x() += 0.01;
    templates.match(cam, place, none);
    templates.match_silhouette(fg);
  }
  EXPECT_EQ(g_allocations.load() - grown, 0);
  EXPECT_LT(grown - before, 40);
}

TEST(MotionTemplates, SilhouetteNeedsAByteMask)
{
  REQUIRE_MODEL(model);
  const Camera cam = test_camera();
  MotionTemplates templates(model, 25);
  templates.match(cam, toward_placement(), empty_field(cam));
  ForegroundMask fg;
  fg.mask = cv::Mat::zeros(480, 640, CV_32F);
  EXPECT_THROW(templates.match_silhouette(fg), std::invalid_argument);
  // An empty mask is no evidence, and a mask with nobody in it fits no template.
  fg.mask = cv::Mat();
  EXPECT_EQ(templates.match_silhouette(fg).silhouette_samples, 0);
  EXPECT_TRUE(std::isnan(templates.match_silhouette(fg).silhouette[0]));
  fg.mask = cv::Mat::zeros(480, 640, CV_8UC1);
  const TemplateMatch &m = templates.match_silhouette(fg);
  EXPECT_GT(m.silhouette_samples, 0);
  EXPECT_DOUBLE_EQ(m.silhouette[4], 1.0);
}

TEST(MotionTemplates, BadInputIsRejectedClearly)
{
  REQUIRE_MODEL(model);
  EXPECT_THROW(MotionTemplates(model, 0), std::invalid_argument);
  EXPECT_THROW(MotionTemplates(model, -25), std::invalid_argument);
  EXPECT_THROW(MotionTemplates(model, kNaN), std::invalid_argument);
  TemplateParams bad;
  bad.min_flow_px = 0;
  EXPECT_THROW(MotionTemplates(model, 25, bad), std::invalid_argument);
  bad = TemplateParams();
  bad.shank_knee = -0.01;
  EXPECT_THROW(MotionTemplates(model, 25, bad), std::invalid_argument);

  MotionTemplates templates(model, 25);
  const Camera cam = test_camera();
  FlowField out;
  for (int state : {-1, 32, 33}) {
    try {
      templates.render(cam, test_placement(), state, cv::Rect(0, 0, 10, 10), 1, out);
      ADD_FAILURE() << "state " << state << " accepted";
    } catch (const std::invalid_argument &e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(state)), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(templates.render(cam, test_placement(), 0, cv::Rect(0, 0, 10, 10), 0, out),
               std::invalid_argument);
  for (double h : {0.0, -1.7, kNaN}) {
    TemplatePlacement p = test_placement();
    p.height = h;
    EXPECT_THROW(templates.render(cam, p, 0, cv::Rect(0, 0, 10, 10), 1, out),
                 std::invalid_argument);
    EXPECT_THROW(templates.match(cam, p, out), std::invalid_argument);
  }
  TemplatePlacement p = test_placement();
  p.heading = kNaN;
  EXPECT_THROW(templates.match(cam, p, out), std::invalid_argument);
  FlowField broken;
  broken.step = 2;
  broken.cols = broken.rows = 4;
  broken.vectors.resize(3);
  broken.valid.resize(16);
  EXPECT_THROW(templates.match(cam, test_placement(), broken), std::invalid_argument);
}
