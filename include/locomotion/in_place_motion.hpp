// SPDX-License-Identifier: LGPL-2.1-or-later
// Places that keep moving without going anywhere: a person on a treadmill or running on the spot.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace locomotion
{

// Settings of InPlaceMotion. Times are in frames (the element converts its seconds).
struct InPlaceParams {
  // Frames a place must stay active before it is kept as foreground (also the activity's time
  // constant in bgsub); 0, the default, turns the finder off. On bench/tuning/treadmill_*.json
  // (speed prior off) 1 s tracked 438 of 600 frames with the mode right on 96 %, 1.5 s 413 on
  // 95 %, 2 s 390 on 94 %. Off by default: on at 2 s for every scene, bench/track-bench.sh lost
  // MOTA on toward_away_640 (0.622 -> 0.143: a walker along the line of sight stays on nearly
  // the same pixels), crossing_three_640 (0.915 -> 0.719) and far_and_axis_1280 (0.854 -> 0.766),
  // where places stayed active for a while after people had walked on.
  int min_frames = 0;
  // Time constant of the activity average (frames).
  double time_constant_frames = 50;
  // A pixel changed when a channel differs from the frame lag_frames before by more than this
  // (grey levels): above sensor noise and compression, below a limb passing over the ground.
  // A lag of about 0.12 s lets the slow sway of a treadmill walker's torso and head count (less
  // than half a pixel per frame at 25 fps), which outlines them for the fill.
  int change_threshold = 20;
  int lag_frames = 3;
  // A pixel is active while it changed in at least this share of recent frames. A walker's legs
  // pass a pixel in a few tenths of a second; a treadmill runner's legs sweep the same pixels in
  // every cycle.
  double min_activity = 0.2;
  // When more than this share of the frame is active the camera moves or the light changes:
  // nothing is kept and every place starts again.
  double max_active_share = 0.25;
  // A kept region whose box is wider or taller than this share of the frame is not one person
  // (a moving texture, a shaken camera's edges) and is left out.
  double max_region_share = 0.9;
};

// Finds the people a background model cannot: present from the first frame and never leaving
// their spot, their body never uncovers the ground behind it, and the pixels their limbs sweep
// alternate between a few colours that the mixture learns as modes, so they fade into the
// background. They are found by motion instead: per pixel, the exponential average of "changed
// since the frame before" (a motion-energy image, after Bobick & Davis, PAMI 2001); a place
// whose pixels stay above min_activity for min_frames in a row is kept, closed over the gaps
// between the limbs and filled, as the region of one or more people in place. Works at half the
// frame's resolution (every second pixel of every second row): the region is an envelope of the
// swept limbs, not a silhouette.
class InPlaceMotion
{
public:
  explicit InPlaceMotion(const InPlaceParams &params = {});

  const InPlaceParams &params() const { return params_; }
  // Takes effect at once; a change of min_frames or of the activity settings restarts.
  void set_params(const InPlaceParams &params);

  // Feeds one 8-bit frame of 1 or 3 channels; another size or type restarts. Reuses its buffers.
  void update(const cv::Mat &frame);
  // Whether the last frame kept any region.
  bool any() const { return any_; }
  // The kept regions at the frame's size (255 inside, 0 elsewhere); valid when any().
  const cv::Mat &region() const { return region_; }
  // Forgets everything; the next frame starts again.
  void reset();

private:
  InPlaceParams params_;
  cv::Size size_;
  int type_ = -1;
  bool started_ = false, any_ = false;
  std::vector<cv::Mat> past_; // the last lag_frames half-resolution frames, a ring
  int next_ = 0, seen_ = 0;
  cv::Mat small_, diff_, largest_, changed_, activity_, active_, idle_, duration_, kept_, filled_;
  cv::Mat region_, kernel_;
  std::vector<std::vector<cv::Point>> contours_;
};

} // namespace locomotion
