// SPDX-License-Identifier: LGPL-2.1-or-later
// Optical flow inside a person's region, only on foreground pixels (the paper's Sec. 2.2 image
// motion).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/video/tracking.hpp>

#include <cstdint>
#include <vector>

namespace locomotion
{

// How the flow is measured.
enum class FlowMethod {
  // Sum of absolute differences over square blocks, exhaustive search, then a sub-pixel
  // Lucas-Kanade step on the block: the paper's method.
  BlockMatching,
  // OpenCV's dense inverse search (Kroeger et al. 2016), coarse to fine: copes with larger motion.
  Dis,
};

// Which displacements block matching tries.
enum class FlowSearch {
  // Every displacement within search_range: the best match of the window, exactly.
  Exhaustive,
  // Every displacement of the window at half resolution, then per sample a descent at full
  // resolution from there, from the best of a 7 x 7 lattice over the window and from zero:
  // about 3x less time on vtest.avi; it can miss the window's best match (a local minimum).
  CoarseToFine,
};

// Settings of the flow measurement (pixels of the images given to FlowEstimator).
struct FlowParams {
  FlowMethod method = FlowMethod::BlockMatching;
  FlowSearch search = FlowSearch::Exhaustive;
  // Side of the matched block (odd, 3 to 15).
  int block_size = 7;
  // Largest displacement searched in x and y, per frame.
  int search_range = 7;
  // Pixels between grid samples.
  int step = 2;
  // A match must beat the mean cost over the search window by this much per block pixel (grey
  // levels), else the block has too little texture to tell its motion. (CoarseToFine takes that
  // mean over a regular lattice of the window, full resolution.)
  double min_contrast = 3.0;
};

// Flow on a grid over one region: sample (c, r) sits at (region.x + c*step, region.y + r*step) of
// the current image and came from (x - dx, y - dy) in the previous one (backward differencing,
// as the paper's model templates).
struct FlowField {
  cv::Rect region;
  int step = 1;
  int cols = 0, rows = 0;
  std::vector<cv::Point2f> vectors;
  std::vector<std::uint8_t> valid;
  // How it was measured: DIS falls back to block matching where the image is too small for its
  // pyramid (see FlowEstimator::dis_fits).
  FlowMethod method = FlowMethod::BlockMatching;
  // Samples measured (valid) in this field.
  int count_valid() const;
};

// What the motion templates read of a person (MotionTemplates::match compares the legs' box, hips
// to toes, widened by its feet-alignment search): the rows of box (head to feet, px) from
// legs_fraction of the feet-to-head span above foot_y, less margin_px, down to the box's bottom;
// the top row on the box's own grid (box.y + k * step), so that the samples are those the whole
// box would have. The whole box where foot_y or head_y is not finite or the feet are not below
// the head.
cv::Rect legs_region(const cv::Rect &box, double foot_y, double head_y, int step,
                     double legs_fraction = 0.8, int margin_px = 8);

// Measures flow between consecutive gray frames inside regions; keeps its scratch buffers so a
// stream allocates only while regions grow.
class FlowEstimator
{
public:
  explicit FlowEstimator(const FlowParams &params = {});

  // Flow of region (clipped to the image) from prev to cur (same size, CV_8UC1). Where mask is
  // given (CV_8UC1, mask_scale mask pixels per image pixel), only samples on foreground (255) are
  // measured; the others are left invalid.
  void compute(const cv::Mat &prev, const cv::Mat &cur, const cv::Rect &region, FlowField &out,
               const cv::Mat &mask = cv::Mat(), double mask_scale = 1.0);

  const FlowParams &params() const { return params_; }

  // Whether DIS (with this estimator's settings) measures an image of this size as given: its
  // coarsest pyramid level, chosen from the size, must not be finer than its finest one, so that
  // every level it works on holds whole patches. OpenCV refuses smaller images or switches the
  // instance to other settings for good, and levels thinner than a patch come out as NaN.
  bool dis_fits(cv::Size size) const;

private:
  // Samples of one grid to match, with their running results: the grid's sample (c, r) lies at
  // origin + (c, r) * step; per sample the best cost so far, the index of its displacement and
  // the sum of the costs of the displacements searched (counted of them).
  struct Sample {
    int index, col;
  };
  struct SampleRow {
    int row, begin, end;
  };
  struct Search {
    cv::Point origin;
    int step = 1;
    std::vector<Sample> samples;
    std::vector<SampleRow> rows;
    std::vector<std::uint16_t> best_cost;
    std::vector<int> best_k;
    std::vector<std::uint32_t> cost_sum;
    int counted = 0;
    // Fills samples and rows from a wanted mask of n_cols x n_rows (row-major); false if none.
    bool collect(const std::vector<std::uint8_t> &wanted, int n_cols, int n_rows);
    void reset();
  };

  void block_matching(const cv::Mat &prev, const cv::Mat &cur, FlowField &out);
  // False (out untouched) where the region is too small to go to half resolution.
  bool coarse_to_fine(const cv::Mat &prev, const cv::Mat &cur, FlowField &out);
  // Block costs (SAD) of s's samples at each of the displacements, in their order, into s's
  // results (reset first). Displacements that move all of work (the pixels the blocks may
  // cover) out of the image are not searched.
  void sad_search(const cv::Mat &prev, const cv::Mat &cur, const cv::Rect &work, int block,
                  const std::vector<cv::Point> &displacements, Search &s);
  // Accepts the match d (cost best) of sample i of out if it lies inside the window and beats
  // the mean cost by min_contrast; then measures its sub-pixel part.
  void accept(const cv::Mat &prev, const cv::Mat &cur, FlowField &out, int i, cv::Point d,
              double best, double mean);
  void dis(const cv::Mat &prev, const cv::Mat &cur, FlowField &out);
  static cv::Point2f refine(const cv::Mat &prev, const cv::Mat &cur, cv::Point p, cv::Point2f d,
                            int half);

  FlowParams params_;
  cv::Ptr<cv::DISOpticalFlow> dis_;
  // Block matching's scratch: the full-resolution samples and (coarse to fine) the half-resolution
  // ones; the displacements searched; the differences of one displacement, their column and block
  // sums and each sample's left column in them (left_); per full-resolution sample its cell of
  // the coarse grid (coarse_of_) and per cell its place in coarse_ (coarse_slot_).
  Search full_, coarse_;
  std::vector<cv::Point> window_, lattice_, coarse_window_;
  std::vector<int> left_, coarse_of_, coarse_slot_;
  std::vector<std::uint8_t> diff_, coarse_wanted_;
  std::vector<std::uint16_t> colsum_, rowsum_;
  // The two frames at half resolution (coarse to fine), grown only when a region needs more.
  cv::Mat half_prev_buf_, half_cur_buf_;
  // Storage behind DIS's inputs and output, grown only when a region needs more.
  cv::Mat dis_cur_buf_, dis_prev_buf_, dis_flow_buf_;
  // Smallest sides DIS takes (dis_fits): the shorter side, and the longer one.
  int dis_short_ = 0, dis_long_ = 0;
  std::vector<std::uint8_t> wanted_;
};

} // namespace locomotion
