// SPDX-License-Identifier: LGPL-2.1-or-later
// The model motion templates of the paper's Sec. 2.2 (Equ. 1) and their distance to the observed
// optical flow (Equ. 2).
#pragma once

#include "locomotion/camera.hpp"
#include "locomotion/flow.hpp"
#include "locomotion/model.hpp"
#include "locomotion/skeleton.hpp"
#include "locomotion/states.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace locomotion
{

// Where a person is and how they move at frame t (one track, one frame).
struct TemplatePlacement {
  // Feet position on the ground at t (m): the ground point under the hips, as a track's ground
  // position and the scene truth's `ground` are.
  Eigen::Vector2d ground = Eigen::Vector2d::Zero();
  // Ground velocity (m/s); the body moves by velocity / fps between frames.
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  double heading = 0;  // radians from +X towards +Y (body x axis)
  double height = 1.7; // stature (m)
  // The person's feet as the tracker sees them (px). The model's feet are aligned to it (paper:
  // "aligning the feet of the model and the human in the image"); NaN: no alignment.
  cv::Point2d foot_px{NAN, NAN};
};

// The foreground of a frame as bgsub labels it: a pixel is the person's where it is 255 (shadow,
// 127, and background, 0, are not). The mask may be coarser than the frame: frame pixel (x, y)
// is mask pixel (x · scale_x, y · scale_y).
struct ForegroundMask {
  cv::Mat mask; // CV_8UC1
  double scale_x = 1, scale_y = 1;
};

// The per-sample term of the template distance (Equ. 2), for observed v and model m.
enum class TemplateDistance {
  // The paper's |v − m| / (|v||m|), made defined near zero: ε·|v − m| / (max(|v|, ε)·max(|m|, ε)).
  // Dimensionless, in [0, 2]; equals the paper's term times ε where both exceed ε; 1 where one
  // vector is zero and the other exceeds ε; 0 where both are zero.
  Paper,
  // |v − m| / (|v| + |m| + ε): in [0, 1), 0 for equal vectors, → 1 for opposite or one-sided
  // motion; large and small motions weigh alike.
  Bounded,
  // Σ|v − m| / Σ(|v| + |m| + ε) over Ω: the paper's "normalised sum of the vector differences"
  // normalised once over the whole box instead of per sample, so that slow, noisy samples (the
  // stance foot) do not weigh as much as the swinging leg. In [0, 1): 0 for identical fields, → 1
  // for a template whose motion the image does not show at all (a standing person).
  Ratio,
};

// A sample's numerator and weight in D (see TemplateDistance).
struct Share {
  double num = 0, den = 0;
};

// Settings of the templates and the distance. Limb widths are fractions of stature, at the two
// ends of each trapezoid (after the segment widths of Drillis & Contini's anthropometry).
struct TemplateParams {
  // Ratio is the default. With true placements (`locomotion-template-bench --tune` on
  // tests/scenes/walk_small.json and bench/tuning/walk_run_tune.json) Bounded and ε = 0.25 px put
  // the best template in the true mode and within ±1 phase in 89 % of 223 walking/running
  // person-frames (Paper: 85 %). In the decoder on tracked people (bench/tuning/*.json), where
  // P(o | stand) = 1 makes the size of D matter, not just its order, Ratio told standing from
  // moving best: mode accuracy 92 % and 97 % against Bounded's 89 % and 98 %, phases within ±1
  // 100 % for both. ε from 0.05 to 0.25 px changed little; 1 px lost standing frames.
  TemplateDistance distance = TemplateDistance::Ratio;
  double min_flow_px = 0.25; // ε: the near-zero floor of Equ. 2's normalisation (px/frame)
  double thigh_hip = 0.10, thigh_knee = 0.068;    // hip → knee
  double shank_knee = 0.064, shank_ankle = 0.048; // knee → ankle
  double foot_heel = 0.048, foot_tip = 0.04;      // heel → toe tip
  // The foot trapezoid runs from the ankle back by foot_back and past the toe joint (the ball of
  // the foot) by foot_front, as fractions of the ankle → toe length.
  double foot_back = 0.15, foot_front = 0.25;
  // The feet alignment is refined by searching image shifts up to this far (px) along the image
  // direction of the heading, keeping the one where the best template fits best: a tracker's
  // ground position lags or leads the body along its path by a few centimetres, enough to
  // mistake the phase. 0: no search.
  double align_search_px = 6.0;
  double arm_shoulder = 0.06, arm_elbow = 0.052;      // shoulder → elbow
  double forearm_elbow = 0.048, forearm_wrist = 0.04; // elbow → wrist
  double torso_hips = 0.19, torso_neck = 0.2;         // hips → neck (hides what is behind it)
};

// Template distances of one track in one frame.
//
// Ω is the legs' box: the union over all 32 templates of the bounding boxes of the thigh, shank
// and foot trapezoids at frame t (hips to toes, feet aligned), clipped to the image (legs_box),
// sampled at the grid points of the observed field that fall inside it. At each sample of Ω, v is
// the observed vector where valid, else (0, 0); m is the template flow where a limb covers the
// sample, else (0, 0). Samples with neither a limb nor valid flow do not count. D is the mean of
// the per-sample term over the counted samples (a mean, so σ does not depend on the person's size).
// A template with no counted sample (e.g. the person is outside the observed field) has D = NaN
// and counted = 0: no evidence for or against it.
struct TemplateMatch {
  std::array<double, kCycleStates> distance{}; // D for states 0..31 (walk 0-15, run 16-31)
  std::array<int, kCycleStates> counted{};     // samples that took part in each state's D
  int samples = 0;                             // grid samples of the observed field in Ω
  // Of those, the ones with valid observed flow. Every state counts them, so whenever
  // valid_samples > 0 every D is finite.
  int valid_samples = 0;
  // D of a still person (zero flow everywhere), over the valid samples of Ω at the chosen
  // alignment: standing's own template. NaN when no sample is valid.
  double still_distance = NAN;
  cv::Rect legs_box; // the legs' bounding box in the image (px)
  cv::Point offset;  // the alignment shift found by the search (px; observed = template + offset)
  // Silhouette distance of each state (MotionTemplates::match_silhouette): 1 − Dice overlap of
  // the template's limbs and the foreground over the legs' box, in [0, 1]; NaN until measured.
  // Where the flow says little (a person walking along the line of sight), what changes with the
  // phase is the legs' shape: feet apart or together, which foot is lower in the image.
  std::array<double, kCycleStates> silhouette{};
  int silhouette_samples = 0;  // grid samples of the legs' box it was measured on
  cv::Point silhouette_offset; // its own alignment shift (px; observed = template + offset)
  // The state of the smallest D (ties: the lower state), -1 when no D is finite.
  int best() const;
};

// Renders the 32 walk/run motion templates of a track and compares them with observed flow.
// Keeps its scratch buffers: a stream allocates only while people grow.
//
// State s's template uses the phase centre φ = (phase + 0.5) / 16 at frame t and the pose one
// frame earlier at φ − 1 / (cycle_duration(mode) × fps), placed at ground − velocity / fps with
// the same heading. The 32 × 2 body-frame poses are computed once, at unit stature; a frame only
// scales, rotates, translates and projects them. Limbs are equicrural trapezoids between the
// projected joints (thighs, shanks, feet, upper arms, forearms, torso), their image widths from
// the stature and each end's depth; where limbs overlap the one nearer the camera wins (depth
// interpolated along the limb, tested per sample). Inside a limb the flow is Equ. 1
// (limb_motion), which includes the body's translation between the frames.
//
// Feet alignment: when foot_px is given, both frames of every template are shifted in the image
// by foot_px − (projection of the ground point under the body at t, i.e. `ground`), so the
// model's feet land where the tracker sees the person's feet.
class MotionTemplates
{
public:
  // fps: the stream's frame rate; the pose "one frame earlier" is at φ − 1 / (cycle duration ×
  // fps). The poses are copied out of the model, which need not outlive this object. Throws
  // std::invalid_argument for non-positive fps, a model without walk/run cycle durations, or
  // non-positive ε / limb widths.
  MotionTemplates(const LocomotionModel &model, double fps, const TemplateParams &params = {});

  // D of all 32 templates against the observed flow, over the legs' box. The result stays valid
  // until the next call. Throws std::invalid_argument for a non-positive or non-finite height,
  // non-finite ground/velocity/heading, or an observed field whose sizes do not agree.
  const TemplateMatch &match(const Camera &camera, const TemplatePlacement &place,
                             const FlowField &observed);

  // The silhouette distances of the 32 templates against a foreground mask, written into the
  // match of the last match() call (the templates stay projected, feet aligned, as it placed
  // them). Sampled on a grid over the legs' box of at most about 1600 samples, with a shift
  // searched up to align_search_px in both image directions (one shift for every state, the
  // one where the best state fits best). A mask that is not CV_8UC1 throws
  // std::invalid_argument.
  const TemplateMatch &match_silhouette(const ForegroundMask &fg);

  // The template's silhouette of one walk/run state (0..31) on the pixels of `region`: 255 where
  // a limb covers the pixel, else 0 (the complement of match_silhouette, for tests and figures).
  void render_silhouette(const Camera &camera, const TemplatePlacement &place, int state,
                         const cv::Rect &region, cv::Mat &out);

  // The model flow of one walk/run state (0..31) sampled on grid (region, step): valid where a
  // limb covers the sample. Throws std::invalid_argument for a state outside 0..31 or step < 1.
  void render(const Camera &camera, const TemplatePlacement &place, int state,
              const cv::Rect &region, int step, FlowField &out);

  const TemplateParams &params() const { return params_; }
  double fps() const { return fps_; }

private:
  // One limb of one template in the image: ends at t, the inverse motion of Equ. 1 as
  // P_{t-1} = inv_linear · P_t + inv_offset, half widths (px) and depths (m) at both ends.
  struct ImageLimb {
    Eigen::Vector2d a, b;
    Eigen::Matrix2d inv_linear;
    Eigen::Vector2d inv_offset;
    double half_a = 0, half_b = 0, depth_a = 0, depth_b = 0;
    bool leg = false;
    bool usable = false;
  };
  // Projects state s's poses placed by `place` into limbs_[s].
  void project_state(const Camera &camera, const TemplatePlacement &place, int state,
                     const Eigen::Vector2d &shift);
  // Image shift of the feet alignment (zero when foot_px is NaN).
  Eigen::Vector2d feet_shift(const Camera &camera, const TemplatePlacement &place) const;
  // Grows the per-sample buffers to at least n samples.
  void reserve(size_t n);
  // Rasterises limbs_[s] on the grid (x0 + c·step, y0 + r·step), c < cols, r < rows, into
  // depth_, flow_ and covered_, listing the covered samples in touched_.
  void rasterise(int state, int x0, int y0, int step, int cols, int rows);

  double fps_;
  TemplateParams params_;
  // Unit-stature body-frame poses of the 32 states at t (index 0) and t − 1 (index 1).
  std::array<std::array<Pose, 2>, kCycleStates> poses_;
  std::array<std::vector<ImageLimb>, kCycleStates> limbs_;
  std::vector<float> depth_;
  std::vector<cv::Point2f> flow_;
  std::vector<std::uint8_t> covered_;
  std::vector<int> touched_;
  // Observed side of Ω: v (zero where invalid), its term against no motion, its validity.
  std::vector<cv::Point2f> seen_;
  std::vector<Share> seen_alone_;
  std::vector<std::uint8_t> seen_valid_;
  std::vector<double> seen_norm_; // |v|
  // Per covered sample of the state being matched: its index in the widened grid, |m| and its
  // share against no observed motion.
  std::vector<int> touched_at_;
  std::vector<double> model_norm_;
  std::vector<Share> model_alone_;
  // Alignment search: offsets (grid samples), per offset the observed-only sums, and per
  // offset × state the distances and counts.
  std::vector<cv::Point> offsets_;
  std::vector<double> base_sum_, base_weight_;
  std::vector<int> base_count_;
  std::vector<double> distances_;
  std::vector<int> counts_;
  std::vector<std::uint8_t> fg_; // foreground on the silhouette grid, widened by the reach
  std::vector<int> fg_count_;    // per offset: foreground samples of the legs' box
  std::vector<double> sil_;      // per offset × state: silhouette distances
  TemplateMatch match_;
};

// The transform T = T_stretch · T_rotation · T_translation of Equ. 1 that carries a limb from
// ends (a0, b0) at t-1 to (a1, b1) at t: translation by a1 − a0, rotation about a1 by the signed
// angle from a0b0 to a1b1, stretch along a1b1 about a1 by |a1b1| / |a0b0|. A limb shorter than
// 1e-9 px in either frame has no direction: T is the translation alone.
Eigen::Affine2d limb_transform(cv::Point2d a0, cv::Point2d b0, cv::Point2d a1, cv::Point2d b1);

// Equ. 1 for one limb: the image motion of a pixel P_t (frame t) of a limb whose ends moved
// from (a0, b0) at t-1 to (a1, b1) at t: P_t − T^{-1}(P_t), T = stretch · rotation · translation.
cv::Point2d limb_motion(cv::Point2d a0, cv::Point2d b0, cv::Point2d a1, cv::Point2d b1,
                        cv::Point2d p1);

// The per-sample term of the distance for observed v and model m (see TemplateDistance).
double flow_difference(cv::Point2d v, cv::Point2d m, const TemplateParams &params);

// A body-frame pose placed in the world: rotated by heading about +Z, moved to ground.
Pose place_pose(const Pose &body, const Eigen::Vector2d &ground, double heading);

} // namespace locomotion
