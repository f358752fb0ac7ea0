// SPDX-License-Identifier: LGPL-2.1-or-later
// Human hypotheses from foreground blobs, gated by the height and width a person would have at
// that place on the ground (after Zhao & Nevatia CVPR 2001, the paper's ref. [12]).
#pragma once

#include "locomotion/background.hpp"
#include "locomotion/camera.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <utility>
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
  // The same in frame pixels, converted to metres at the person; the larger of the two is added.
  // The mask's clean-up and a blurred video take a pixel or two off the head and the feet: about
  // 0.2 m of a person 25 px tall, next to nothing of one 150 px tall.
  double height_tolerance_px = 3.0;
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
  // Column profile of a blob (foreground per column as a fraction of the image height of a
  // min_height_m person there). A blob is cut where the profile falls below cut_column_fill
  // between two parts that are each of a person's height (a hand held between two people, a
  // flapping tape that joins two blobs), at the profile's lowest column there; the people keep
  // the columns next to them down to trim_column_fill (legs astride, an arm swinging) and lose
  // those below it at their sides (what they carry, the tape). 0 turns either off.
  // A part is a person's if it is of a person's height and at least min_part_width_m wide
  // (narrower ones are halves of a person, as a pole in front of them leaves).
  double cut_column_fill = 0.05;
  double trim_column_fill = 0.05;
  double min_part_width_m = 0.25;
  // Fragments that lie within the box where a tracked person is expected (at least
  // expected_inside of each fragment's box inside it, the box grown by expected_margin of its
  // width and height per side) are taken as pieces of that person and merged first; such a
  // merge needs only guided_fill_ratio of min_fill (the track is the evidence the fill lacks).
  double expected_inside = 0.7;
  double expected_margin = 0.15;
  double guided_fill_ratio = 0.5;
  // A blob that holds two or more expected people side by side (each expected box's centre
  // column inside it, their feet within expected_depth_band of the box's height of the blob's
  // bottom) and shows no heads to split at is cut between them, at the lowest column of its
  // profile in the middle half between each two centres, if every part is a plausible person:
  // people who walk together keep their own boxes.
  // Expected people whose centres are closer than min_expected_gap of their mean width are not
  // split apart (one person tracked twice, or one behind the other).
  double expected_depth_band = 0.2;
  double min_expected_gap = 0.7;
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

// Image height (pixels) of a person height_m tall standing with the feet on each image row, at
// the middle column, into rows (one value per row of the camera's image; 0 where the row does
// not see the ground, or the person would not be in front of the camera): what a background
// model needs to fit its clean-up to the people's size (BackgroundSubtractor::set_person_heights).
void person_image_heights(const Camera &camera, double height_m, std::vector<double> &rows);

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
  // The height gate, its tolerance widened by height_tolerance_px at the hypothesis's own scale.
  bool height_ok(const PersonHypothesis &h) const;
  bool plausible(const PersonHypothesis &p, double min_fill) const;
  // Trims and cuts the fragments at columns of too little foreground (see min_column_fill).
  void separate(const Camera &camera);
  // Frame-pixel box of the foreground within mask columns c0..c1 (exclusive) of mask box roi;
  // empty if there is none.
  cv::Rect foreground_box(const cv::Rect &roi, int c0, int c1) const;
  // Merges the fragments that lie in one expected box only (see DetectionParams).
  void merge_expected(const Camera &camera, const std::vector<cv::Rect> &expected);
  // Merges overlapping pairs of fragments too short alone into plausible people.
  void merge_pairs(const Camera &camera);
  // Splits a box between the expected people side by side in it (see expected_depth_band);
  // appends the parts and returns true if there are two or more and all are plausible.
  bool split_expected(const Camera &camera, const cv::Rect &box,
                      const std::vector<cv::Rect> &expected, std::vector<PersonHypothesis> &people);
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
  std::vector<Fragment> fragments_, pieces_;
  std::vector<int> top_, bottom_, heads_;
  // The mask's foreground as 0/1 (frame-sized, rebuilt per frame), its column sums over one
  // fragment (a full-width row, used in part) and the column runs of body found there.
  cv::Mat fg_, column_sums_;
  struct Run {
    int c0, c1;          // mask columns, c1 exclusive
    cv::Rect box;        // frame pixels
    bool person = false; // a person's height and width by itself
  };
  std::vector<Run> runs_;
  // Centre column and width (mask pixels) of each expected person in one box.
  std::vector<std::pair<double, double>> centres_;
};

} // namespace locomotion
