// SPDX-License-Identifier: LGPL-2.1-or-later
// Statistical background subtraction with shadow suppression (the paper's Sec. 2 front end).
#pragma once

#include "locomotion/in_place_motion.hpp"

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace locomotion
{

// Which OpenCV background model to run.
enum class BackgroundMethod { Mog2, Knn };

// Mask values written by BackgroundSubtractor::apply.
constexpr unsigned char kMaskBackground = 0;
constexpr unsigned char kMaskShadow = 127;
constexpr unsigned char kMaskForeground = 255;

// Settings of the background model; defaults are OpenCV's except where noted.
struct BackgroundParams {
  BackgroundMethod method = BackgroundMethod::Mog2;
  int history = 500;
  // MOG2: squared Mahalanobis distance; KNN: squared distance threshold (OpenCV default 400).
  double var_threshold = 16.0;
  // < 0: automatic (1 / min(frames seen, history)); 0: frozen model; 1: last frame only.
  double learning_rate = -1.0;
  bool detect_shadows = true;
  // A pixel darker than the background by a factor in [shadow_threshold, 1) with the same colour
  // is shadow (OpenCV's tau, default 0.5); raise it when dark clothes on a light ground are taken
  // for shadow.
  double shadow_threshold = 0.5;
  // A cast shadow darkens the ground but leaves its texture visible; clothes of the ground's
  // colour hide it. A pixel the model takes for shadow is foreground when, in the
  // shadow_window px square around it, the gray frame correlates with the gray background by
  // less than shadow_min_correlation (normalised cross-correlation, after Jacques, Jung & Musse,
  // SIBGRAPI 2005). Where the background is too flat to tell (local standard deviation below
  // shadow_min_texture gray levels) the pixel stays shadow. 0 turns the test off.
  double shadow_min_correlation = 0.4;
  int shadow_window = 5;
  double shadow_min_texture = 6.0;
  // Side of the square structuring element for opening then closing; 0 disables clean-up.
  int morph_size = 3;
  // Connected components smaller than this many pixels (in processing resolution) are dropped.
  int min_blob_area = 50;
  // Where the image height of the smallest person is known (set_person_heights), the clean-up
  // fits the people there, by the row of each region's bottom (where its feet would be). A leg
  // is about a twelfth of a stature wide: a region whose person there is shorter than
  // cleanup_statures times morph_size is neither opened nor closed (the kernel would erase the
  // legs of a person 25 px tall). It is kept from small_person_area times the square of that
  // height up (a fifth of the box, a quarter as wide as tall, of that person: a head and
  // shoulders, or a leg), when that is below min_blob_area. 0 turns either off. Rows whose
  // person is shorter than min_fitted_height px keep the settings as given: such people are
  // noise-sized, and so is what would be kept there (near the horizon).
  double cleanup_statures = 12.0;
  double small_person_area = 0.05;
  double min_fitted_height = 16.0;
  // false: the clean-up is the same everywhere, heights or not (upright_shadow still reads them).
  bool fit_cleanup = true;
  // Where person heights are known, shadow that stands upright is a person: a cast shadow lies
  // on the ground, which the camera foreshortens (a shadow 0.5 m deep 34 m away is 2 px tall
  // where a person is 27 px), while a dark figure in blurred video, its texture lost to the
  // blur, passes the model's shadow test from head to feet. A vertical run of the mask (shadow
  // or foreground, with gaps of up to a tenth of the smallest person's height at its rows) is
  // a person when it and its shadow pixels alone each span upright_shadow times that person's
  // height at its bottom row: its shadow pixels turn foreground, but for its bottom
  // upright_trim of that height, where the cast shadow's blurred edge reaches below the feet
  // (the feet give the ground position). Applied where that person is shorter than
  // upright_max_height px (larger people keep their texture, and the texture test above
  // restores them; on vtest.avi, whose people are 50 px tall and more, the rule applied
  // everywhere cost identities) and at least min_fitted_height. 0 turns it off.
  double upright_shadow = 0.5;
  double upright_trim = 0.15;
  double upright_max_height = 36.0;
  // People who move in place from the first frame on (a treadmill), whom the model learns into
  // the background: found by their motion and added to the mask (InPlaceMotion).
  InPlaceParams in_place;
};

// One connected foreground region, in the pixel coordinates of the mask it was found in.
struct Blob {
  cv::Rect box;
  int area = 0;
  cv::Point2d centroid;
};

// Zivkovic's adaptive Gaussian mixture per pixel (ICPR 2004; Zivkovic & van der Heijden, PRL
// 2006) with OpenCV's MOG2 arithmetic and defaults (modules/video, 4.x): the same masks and
// background image bit for bit (test_background compares them), kept here so that a pass can
// classify some pixels without learning and learn others from another image at once.
// 8-bit frames of 1 or 3 channels.
class Mog2Model
{
public:
  Mog2Model(int history, double var_threshold, bool detect_shadows, double shadow_threshold);

  // cv::BackgroundSubtractorMOG2::apply: learns frame and writes its mask (0, 127 shadow, 255).
  // learning_rate < 0: automatic; >= 1 restarts the model first; a new size or type too.
  void apply(const cv::Mat &frame, cv::Mat &mask, double learning_rate);
  // Equals apply(frame, held_mask, 0) then apply(composite, mask, learning_rate), where
  // composite is frame with background (same size and type) pasted into the held rectangles,
  // and then held_mask copied into mask inside them, in one pass: mask is the learning-free
  // classification of frame inside the rectangles (clipped to the frame), the learning pass's
  // outside. The model must have seen a frame of this size and type.
  void apply_held(const cv::Mat &frame, const cv::Mat &background,
                  const std::vector<cv::Rect> &held, cv::Mat &mask, double learning_rate);
  // cv::BackgroundSubtractorMOG2::getBackgroundImage.
  void background_image(cv::Mat &out) const;
  // apply calls since the model (re)started, as OpenCV counts them (apply_held counts 2).
  long frames() const { return frames_; }

  // One pass's constants (OpenCV's names: alphaT, Tb, TB, Tg, ...).
  struct Step {
    float alpha, alpha1, prune, tb, big_tb, tg, var_init, var_min, var_max, tau;
    bool shadows;
  };

private:
  void initialize(cv::Size size, int type);
  // Counts the pass, restarts the model where OpenCV would, and returns the pass's constants.
  Step begin(const cv::Mat &frame, double learning_rate);
  template <int CN>
  void run(const cv::Mat &frame, const cv::Mat *background, const std::vector<cv::Rect> *held,
           const Step &learn, const Step *still, cv::Mat &mask);

  int history_;
  float var_threshold_;
  bool detect_shadows_;
  float tau_;
  cv::Size size_;
  int type_ = -1;
  long frames_ = 0;
  // OpenCV's layout: per pixel its nmixtures (weight, variance) pairs; per pixel its nmixtures
  // channel means; per pixel the modes in use. (One plane per mode index, so that a pixel with
  // one mode reads 20 bytes, was slower: five streams through memory instead of two.)
  std::vector<float> gauss_, means_;
  std::vector<unsigned char> modes_;
  // Scratch of apply_held: which pixels the rectangles hold.
  std::vector<unsigned char> held_map_;
};

// A background model over a stream of same-size BGR or gray frames.
class BackgroundSubtractor
{
public:
  explicit BackgroundSubtractor(const BackgroundParams &params = {});

  // Feeds one frame; writes the cleaned mask (0 background, 127 shadow when shown, 255
  // foreground) into mask and the foreground blobs into blobs. A frame of another size or type
  // than the last one resets the model. Reuses the buffers of mask and blobs.
  void apply(const cv::Mat &frame, cv::Mat &mask, std::vector<Blob> &blobs,
             bool keep_shadows = false);
  // As apply above, but the model learns nothing inside the held rectangles (frame pixels of
  // this subtractor, e.g. the boxes of people a tracker holds), so a person who stands still
  // there stays foreground; outside them learning is as usual. Rectangles are clipped to the
  // frame; none, or a model that has not seen a frame yet, is the plain apply.
  // MOG2 classifies held pixels exactly (a learning-rate-0 pass); KNN has no learning-free
  // pass, so its held pixels are foreground where they differ from the background image by
  // more than var_threshold (squared distance), and are never marked as shadow.
  void apply(const cv::Mat &frame, const std::vector<cv::Rect> &held, cv::Mat &mask,
             std::vector<Blob> &blobs, bool keep_shadows = false);

  // Forgets everything learned; the next frame starts a new model.
  void reset();

  // Settings that take effect at the next frame without restarting the model.
  void set_learning_rate(double rate);
  void set_cleanup(int morph_size, int min_blob_area);
  void set_in_place(const InPlaceParams &params);
  // The image height (processing pixels) of the smallest person that matters, standing with the
  // feet on each row of the frame (one value per row; 0 where the row does not see the ground),
  // as a tracker with a calibrated camera knows it: the clean-up then fits the people's size
  // (see cleanup_statures, small_person_area), and so does the shadow test (upright_shadow).
  // Empty, or of another length than the frame's rows: unknown, the clean-up is the same
  // everywhere. Takes effect at the next frame.
  void set_person_heights(const std::vector<float> &rows);
  // BackgroundParams::fit_cleanup and upright_shadow, without a restart of the model.
  void set_person_fit(bool fit_cleanup, double upright_shadow);
  const std::vector<float> &person_heights() const { return person_heights_; }

  const BackgroundParams &params() const { return params_; }
  // Frames fed since the last reset.
  long frames() const { return frames_; }

private:
  void create();
  // Validates the frame and (re)creates the model for its size and type.
  void prepare(const cv::Mat &frame);
  // The model's learning rate for the next frame, as OpenCV would choose it when automatic.
  double effective_learning_rate() const;
  // Takes the model's background image into background_ unless the copy there is recent.
  void refresh_background();
  // Turns raw_'s shadow pixels that hide the background's texture into foreground.
  void restore_textured_shadows(const cv::Mat &frame);
  // Turns raw_'s shadow pixels that stand upright into foreground (see upright_shadow).
  void restore_upright_shadows();
  static void check_person_fit(double upright_shadow);
  bool tests_shadow_texture() const
  {
    return params_.detect_shadows && params_.shadow_min_correlation > 0;
  }
  // Cleans raw_ into mask, adds the places that move in place (frame feeds them), and finds the
  // blobs (shadows kept as 127 if asked).
  void finish(const cv::Mat &frame, cv::Mat &mask, std::vector<Blob> &blobs, bool keep_shadows);
  // Writes into raw_, inside the held rectangles only, the classification of frame against the
  // model without learning (see the held apply).
  void classify_held(const cv::Mat &frame);
  // KNN's apply into raw_, with this subtractor's own random state (see knn_rng_state_).
  void apply_knn(const cv::Mat &frame, double learning_rate);

  BackgroundParams params_;
  cv::Ptr<cv::BackgroundSubtractor> model_; // KNN
  // OpenCV's KNN draws which of its samples to replace from cv::theRNG(), the calling thread's
  // own generator, so its masks would depend on what else that thread drew before (a GStreamer
  // streaming thread is reused from a pool, by other streams too). The subtractor keeps its own
  // state and swaps it in for each apply: a stream's masks are the same whichever thread runs it.
  uint64_t knn_rng_state_ = cv::RNG().state;
  std::unique_ptr<Mog2Model> mog2_;
  cv::Size size_;
  int type_ = -1;
  long frames_ = 0;
  cv::Mat kernel_;
  cv::Mat raw_, labels_, stats_, centroids_;
  // See set_person_heights; per row of the frame, whether the kernel fits the people there and
  // the smallest component kept whose bottom is there (both empty: the same everywhere).
  std::vector<float> person_heights_;
  std::vector<unsigned char> row_cleaned_;
  std::vector<int> row_min_area_;
  // Rows of the top of the mask that hold every region whose bottom row is not cleaned: to the
  // last such row and one more, so that a region going on below it ends in a cleaned row there
  // (0: every row is cleaned).
  int kept_rows_ = 0;
  // restore_upright_shadows' scratch: per column, the open run of mask (first and last row,
  // shadow pixels), and the runs found upright.
  struct ColumnRun {
    int top = -1, last = -1, shadows = 0;
  };
  std::vector<ColumnRun> column_runs_;
  std::vector<cv::Vec3i> upright_runs_;                           // column, first row, last row
  int upright_end_ = 0;                                           // rows scanned (see fit_cleanup)
  cv::Mat uncleaned_, kept_labels_, kept_stats_, kept_centroids_; // of the kept_rows_ only
  // Restores into the cleaned mask the regions of uncleaned_ whose bottom row is not cleaned.
  void keep_small_regions(cv::Mat &mask);
  // Applies person_heights_ to the current settings (after set_cleanup, set_person_heights).
  void fit_cleanup();
  InPlaceMotion in_place_;
  // Scratch of the held apply: clipped rectangles, the background image, the frame with the
  // background pasted into the held rectangles, and the learning-free classification.
  std::vector<cv::Rect> held_;
  cv::Mat background_, composite_, held_raw_;
  // Scratch of the shadow texture test, one tile (grown by the window) at a time: gray frame and
  // background, their product, and the integral images of the window sums.
  std::vector<char> shadow_tiles_;
  cv::Mat tile_gray_[2], tile_product_, tile_sum_[2], tile_sqsum_[2], tile_cross_;
  // frames_ when background_ was last taken from the model (-1: never for this model).
  long background_at_ = -1;
};

// Finds connected components of mask == 255 of at least min_area pixels; drops smaller ones from
// mask as well. labels, stats and centroids are scratch buffers kept by the caller.
void find_blobs(cv::Mat &mask, int min_area, std::vector<Blob> &blobs, cv::Mat &labels,
                cv::Mat &stats, cv::Mat &centroids);
// As above, but a component whose bottom row is y needs row_min_area[y] pixels (one value per
// row of mask; min_area for all when empty).
void find_blobs(cv::Mat &mask, int min_area, const std::vector<int> &row_min_area,
                std::vector<Blob> &blobs, cv::Mat &labels, cv::Mat &stats, cv::Mat &centroids);

} // namespace locomotion
