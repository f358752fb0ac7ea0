// SPDX-License-Identifier: LGPL-2.1-or-later
// Multi-person tracking on the ground plane of a calibrated camera (the paper's Sec. 2 front
// end, after its ref. [12]): detections from blobs, a constant-velocity Kalman filter per person,
// global assignment per frame, and a track lifecycle.
#pragma once

#include "locomotion/appearance.hpp"
#include "locomotion/background.hpp"
#include "locomotion/camera.hpp"
#include "locomotion/person_detector.hpp"
#include "locomotion/tracker_assignment.hpp"
#include "locomotion/tracker_kalman.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace locomotion
{

// Settings of the tracker; the GStreamer element exposes them as properties.
struct TrackerParams {
  // Height and width gates, head splitting and fragment merging (`min-height`, `max-height`).
  DetectionParams detection;
  // Kalman filter noise levels.
  GroundKalmanNoise kalman;
  // A detection may join a track if its squared Mahalanobis distance from the prediction is at
  // most gate_chi2 (9.21: 99 % for 2 degrees of freedom) and it is at most gate_max_m metres
  // from the predicted position (caps the gate of long-lost tracks).
  double gate_chi2 = 9.21;
  double gate_max_m = 1.5;
  // A detection whose box overlaps a track's last box by at least this IoU may still join it
  // when the ground gate rejects it: a mask that loses the feet for a frame moves the foot point
  // far in depth while the box barely moves.
  double gate_iou = 0.4;
  // Added to the squared Mahalanobis distance of a detection within the gate: image_cost times
  // (1 - IoU)² of its box with the track's predicted box. A person's column in the image is
  // measured far better than their depth, which tells apart people walking side by side.
  double image_cost = 9.21;
  // Also added: appearance_cost times the Bhattacharyya distance between the track's colour
  // appearance and the detection's (0 for equal hue-saturation-value histograms of their
  // foreground's upper body and legs, 1 for disjoint ones), when the frame is given: of two
  // people side by side or
  // passing, each keeps the box of their own clothes. The track's appearance follows its matched
  // detections at appearance_rate per frame. 0 turns it off. The cost is the gate's, as
  // image_cost is: wholly other clothes cost as much as the farthest match the gate admits.
  // vtest.avi 0-399 (bench/real-bench.sh), MOTA / IDF1 at cost 0, 4, 9.21, 12, 16, 20: 0.686 /
  // 0.617, 0.707 / 0.693, 0.705 / 0.669, 0.694 / 0.737, 0.689 / 0.800, 0.683 / 0.706 (identity
  // scores move by whole swaps of long tracks); on the tuning scenes (locomotion-track-bench
  // bench/tuning/*.json) 9.21 is better than 0 or equal on each, other_subject_10fps MOTA 0.732
  // -> 0.832. Those figures are of one histogram of the whole body; one of the upper body and
  // one of the legs (vtest at 9.21, with drop_seconds 3): MOTA 0.703 both, IDF1 0.718 -> 0.747,
  // 31 -> 26 identity switches, the tuning scenes as before.
  double appearance_cost = 9.21;
  double appearance_rate = 0.1;
  // A lost track that the gates above leave unmatched may take an unmatched detection within
  // the distance a person moving at reacquire_speed_mps covers since it was last seen (plus
  // twice the measurement noise, at most gate_max_m), if their heights differ by at most
  // reacquire_height_m: a person who starts to run, or reappears from behind something, keeps
  // their id.
  double reacquire_speed_mps = 4.0;
  double reacquire_height_m = 0.2;
  // Once a track's height is known (after this many hits), a detection shorter than it by more
  // than short_detection_m, or than short_detection_px frame pixels at the person where that is
  // more, has lost its feet: its ground position is taken under the head. A blurred mask takes
  // a pixel or two off a small person's head and feet or adds them (3 px, as the detector's
  // height gate allows, is 0.2 m of a person 26 px tall: on the tuning scene of a dark walker
  // that tall, small_far_dark_tune, a track height 2 px too tall and boxes 2-3 px shorter while
  // they ran put them under the head, 1.2 m off; MOTA there -0.222 without, 0.622 with).
  int height_known_hits = 5;
  double short_detection_m = 0.08;
  double short_detection_px = 3.0;
  // `confirm-frames`: a tentative track is confirmed once matched in this many frames (its
  // first included); it is dropped as soon as it misses tentative_drop_frames frames in a row.
  int confirm_frames = 5;
  int tentative_drop_frames = 2;
  // `drop-time`: a confirmed track that goes unmatched is lost (its position predicted, the
  // track not reported as a person seen); once it has been lost this many seconds it is
  // removed. In seconds, not frames, so that a hidden person is waited for as long at 7 fps as
  // at 50. Tuned on bench/tuning (locomotion-track-bench --humantrack=drop-time=T) and vtest.avi
  // 0-399 (bench/real-bench.sh): 1, 1.5, 2, 3 and 4.3 s (4.3 s is the former 30 frames at
  // vtest's 7 fps) score alike on the tuning scenes but for speeds_tune, IDF1 0.669 up to 2 s,
  // 0.793 from 3 s; on vtest MOTA / IDF1 0.703 / 0.718 at 2 and 3 s, 0.705 / 0.669 at 4.3 s (a
  // track that coasts longer takes someone else's place when it is found again).
  double drop_seconds = 3.0;
  // `drop-frames`: a lost track is also removed after this many consecutive unmatched frames,
  // whichever comes first (0: no limit in frames).
  int drop_frames = 0;
  // An unmatched confirmed track whose box is still at least this fraction foreground stays
  // confirmed and keeps its place (a person standing still whose blob merged with something).
  double hold_fill = 0.5;
  // Below this speed (m/s) a person is standing: the heading is kept.
  double standing_speed_mps = 0.3;
  // The height estimate is the running mean of the last height_frames measured heights
  // (exponential once that many are seen).
  int height_frames = 30;
  // Hold regions are the confirmed tracks' boxes grown by this fraction of their size per side.
  double hold_margin = 0.15;
};

// Lifecycle of a track.
enum class TrackStatus { Tentative, Confirmed, Lost };

// One tracked person: image measurements in frame pixels, the rest on the ground (metres).
struct Track {
  int id = 0; // unique in the tracker's lifetime, from 1
  TrackStatus status = TrackStatus::Tentative;
  cv::Rect box;        // last detected box, or the predicted one while lost
  cv::Point2d foot_px; // projection of the ground position
  cv::Point2d head_px; // projection of the head top (ground position + height)
  Eigen::Vector2d ground = Eigen::Vector2d::Zero();   // filtered foot position
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero(); // m/s on the ground
  double height_m = 0;                                // smoothed
  double width_m = 0;                                 // smoothed, as the box's width
  double speed_mps = 0;
  // Direction of motion, radians from +X towards +Y, in (-π, π]; kept while standing; 0 until
  // the person has first moved faster than standing_speed_mps.
  double heading = 0;
  bool heading_known = false;
  // Exponential average (factor 0.2 per frame) of whether the track was matched, in [0, 1].
  double confidence = 0;
  double first_seen = 0, last_seen = 0; // frame times (s) of the first and last detection
  int age = 0;                          // frames since the track was created
  int hits = 0;                         // frames with a matched detection
  int misses = 0;                       // consecutive frames without one
  Appearance appearance;                // colours of the foreground in its box (may be empty)
};

// Tracks people from per-frame foreground masks and blobs. Not thread-safe; one per stream.
class PersonTracker
{
public:
  // Throws std::invalid_argument naming the first inconsistent setting.
  PersonTracker(const Camera &camera, const TrackerParams &params = {});

  // One frame: mask GRAY8 (255 foreground) mask_scale times coarser than the frame (1 = frame
  // resolution), blobs in frame pixels, the frame time in seconds (strictly increasing).
  // Throws std::invalid_argument on a bad mask or a time that does not increase.
  void update(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
              double t_seconds);
  // The same with the frame itself (8-bit BGR or BGRA/BGRx, frame pixels), whose colours tell
  // people apart (see appearance_cost); an empty frame: positions only.
  void update(const cv::Mat &mask, double mask_scale, const std::vector<Blob> &blobs,
              double t_seconds, const cv::Mat &frame);

  // Live tracks (tentative, confirmed and lost), oldest first.
  const std::vector<Track> &tracks() const { return tracks_; }
  // The person hypotheses of the last frame (for drawing and debugging).
  const std::vector<PersonHypothesis> &detections() const { return detections_; }
  // Frame-pixel boxes (clipped to the frame) that the background model must not learn: the
  // confirmed tracks' boxes grown by hold_margin. Feed them to BackgroundSubtractor's held
  // apply, scaled to its pixels.
  std::vector<cv::Rect> hold_regions() const;
  // As above, into a reused vector.
  void hold_regions(std::vector<cv::Rect> &out) const;

  // Forgets all tracks (e.g. after a seek); ids keep counting.
  void reset();

  const TrackerParams &params() const { return params_; }
  const Camera &camera() const { return camera_; }

private:
  // A track with its filter and whether it was detected this frame.
  struct Entry {
    Track track;
    GroundKalman filter;
    bool detected = false;
    double lost_since = 0; // frame time (s) at which the track was last found lost
  };
  void predict_all(double dt);
  void associate();
  // Second pass: lost tracks against the detections left over (see reacquire_speed_mps).
  void reacquire(double t);
  void apply_match(Entry &e, const PersonHypothesis &d, double t);
  // The ground point a detection gives this track: its foot point, or the point under its head
  // at the track's height when it is too short (feet lost; *feet_lost says which).
  Eigen::Vector2d measured_ground(const Track &k, const PersonHypothesis &d,
                                  bool *feet_lost = nullptr) const;
  void apply_miss(Entry &e, const cv::Mat &mask, double mask_scale, double t);
  // Whether a lost track has been lost for drop_seconds (or drop_frames) at frame time t.
  bool lost_too_long(const Entry &e, double t) const;
  // Updates the track's ground, image and motion fields from its filter.
  void refresh(Entry &e) const;
  // Frame-pixel box of an upright person standing at a ground point (empty if not in view).
  cv::Rect upright_box(const Eigen::Vector2d &ground, double height_m, double width_m) const;

  Camera camera_;
  TrackerParams params_;
  PersonDetector detector_;
  AssignmentSolver solver_;
  std::vector<Entry> entries_;
  std::vector<Track> tracks_;
  std::vector<PersonHypothesis> detections_;
  AppearanceMeter appearance_meter_;
  std::vector<Appearance> detection_appearance_; // of detections_, this frame
  std::vector<cv::Rect> expected_, predicted_;   // predicted boxes of the confirmed, of all
  std::vector<double> cost_;
  std::vector<int> match_, rows_, cols_, second_match_;
  std::vector<char> used_;
  double last_t_ = 0;
  bool started_ = false;
  int next_id_ = 1;
};

} // namespace locomotion
