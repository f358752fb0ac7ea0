// Human hypotheses from foreground blobs, gated by the height and width a person would have at
// that place on the ground (after Zhao & Nevatia CVPR 2001, the paper's ref. [12]).
#pragma once

#include "locomotion/background.hpp"
#include "locomotion/camera.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace locomotion
{

// Gates and shape constants of the detector (metres in the world).
struct DetectionParams {
  // Accepted standing height of a person (the `min-height`, `max-height` properties).
  double min_height_m = 1.5;
  double max_height_m = 2.0;
  // Added to both ends of the height gate: partial masks lose feet to shadows or hair to the
  // background.
  double height_tolerance_m = 0.1;
  // Accepted image width of one person, converted to metres at the foot point (a walker's
  // spread legs and swinging arms reach ~0.9 m side on; a running stride more).
  double min_width_m = 0.2;
  double max_width_m = 1.2;
  // Head candidates in a blob closer than this are one person.
  double min_separation_m = 0.4;
  // A head candidate's contour must be this much higher than the highest contour between 0.7
  // and 1 shoulder_half_width_m to each side: a head stands out above the shoulders, a car roof
  // does not.
  double head_rise_m = 0.12;
  double shoulder_half_width_m = 0.25;
  // Fraction of foreground pixels a person's box must hold (rejects sparse chance merges).
  double min_fill = 0.25;
  // Fragments that lie within the box where a tracked person is expected (at least
  // expected_inside of each fragment's box inside it, the box grown by expected_margin of its
  // width and height per side) are taken as pieces of that person and merged first; such a
  // merge needs only guided_fill_ratio of min_fill (the track is the evidence the fill lacks).
  double expected_inside = 0.7;
  double expected_margin = 0.15;
  double guided_fill_ratio = 0.5;
};

// One detected person in frame pixels and on the ground.
struct PersonHypothesis {
  cv::Rect box;                                     // frame pixels
  cv::Point2d foot_px;                              // bottom of the person (its ground contact)
  cv::Point2d head_px;                              // top of the head
  Eigen::Vector2d ground = Eigen::Vector2d::Zero(); // foot point on the ground (metres)
  double height_m = 0;
  double width_m = 0;
};

// Image pixels per metre across the view (along the camera's x axis laid flat on the ground) at
// a ground point: the scale at which a person's width is seen.
double across_px_per_m(const Camera &camera, const Eigen::Vector3d &ground);

// Fraction of a frame-pixel box that is foreground (255) in a mask mask_scale times coarser than
// the frame; 0 for a box outside the mask.
double foreground_fraction(const cv::Mat &mask, double mask_scale, const cv::Rect &frame_box);

// Turns blobs into person hypotheses: merges fragments of one person, splits blobs that hold
// several people side by side at their head candidates, and gates each by height and width.
// Blobs touching the left or right image border are skipped (their width is unknown).
class PersonDetector
{
public:
  // Throws std::invalid_argument naming the first inconsistent setting.
  explicit PersonDetector(const DetectionParams &params = {});

  // mask: GRAY8, 255 foreground, in pixels mask_scale times coarser than the frame (1 = frame
  // resolution); blobs: boxes in frame pixels; camera: in frame pixels. Writes the people found
  // into people (buffer reused). Throws std::invalid_argument on a mask of another type or a
  // size that does not match the camera image at that scale.
  void detect(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
              const Camera &camera, std::vector<PersonHypothesis> &people);
  // As above, with the frame-pixel boxes where tracked people are expected (a tracker's
  // predictions): fragments inside one of them, and in no other, are merged into that person
  // when their union is a plausible person.
  void detect(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
              const Camera &camera, const std::vector<cv::Rect> &expected,
              std::vector<PersonHypothesis> &people);

  const DetectionParams &params() const { return params_; }

private:
  // Hypothesis of one upright person filling box with the head at column head_x (frame
  // pixels); false if the foot does not see the ground.
  bool measure(const Camera &camera, const cv::Rect &box, double head_x,
               PersonHypothesis &out) const;
  // Frame column of the middle of the foreground at the top of a box.
  double top_centre_x(const cv::Rect &frame_box) const;
  bool height_ok(double h) const;
  bool plausible(const PersonHypothesis &p, double min_fill) const;
  // Merges the fragments that lie in one expected box only (see DetectionParams).
  void merge_expected(const Camera &camera, const std::vector<cv::Rect> &expected);
  // Merges overlapping pairs of fragments too short alone into plausible people.
  void merge_pairs(const Camera &camera);
  // Splits one wide box at its head candidates; appends the plausible people.
  void split(const Camera &camera, const cv::Rect &box, std::vector<PersonHypothesis> &people);

  DetectionParams params_;
  // Per-frame view of the input and reused scratch buffers.
  cv::Mat mask_;
  double scale_ = 1;
  // A blob, or a union of blobs, on its way to becoming a person.
  struct Fragment {
    cv::Rect box;
    bool alone_ok = false; // a person's height by itself
    bool guided = false;   // merged inside an expected box: the lower fill applies
    int owner = -1;        // the one expected box that holds it, or < 0
  };
  // Foreground fraction a fragment's person must reach.
  double fill_needed(bool guided) const
  {
    return guided ? params_.guided_fill_ratio * params_.min_fill : params_.min_fill;
  }
  std::vector<Fragment> fragments_;
  std::vector<int> top_, bottom_, heads_;
};

} // namespace locomotion
