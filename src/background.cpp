// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/background.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

BackgroundSubtractor::BackgroundSubtractor(const BackgroundParams &params) : params_(params)
{
  if (params_.history < 1)
    throw std::invalid_argument("background history must be at least 1 frame");
  if (params_.var_threshold <= 0)
    throw std::invalid_argument("background variance threshold must be positive");
  if (!(params_.shadow_threshold > 0 && params_.shadow_threshold < 1))
    throw std::invalid_argument("shadow threshold must be between 0 and 1 (exclusive)");
  if (!(params_.shadow_min_correlation >= 0 && params_.shadow_min_correlation <= 1))
    throw std::invalid_argument("shadow minimum correlation must be within [0, 1] (0: no test)");
  if (params_.shadow_window < 3 || params_.shadow_window % 2 == 0 || params_.shadow_window > 31)
    throw std::invalid_argument("shadow window must be an odd number of pixels from 3 to 31");
  if (!(params_.shadow_min_texture >= 0))
    throw std::invalid_argument("shadow minimum texture must not be negative (gray levels)");
  set_learning_rate(params_.learning_rate);
  set_cleanup(params_.morph_size, params_.min_blob_area);
}

void BackgroundSubtractor::set_learning_rate(double rate)
{
  if (rate > 1)
    throw std::invalid_argument(
        "background learning rate must be at most 1 (or < 0 for automatic)");
  params_.learning_rate = rate;
}

void BackgroundSubtractor::set_cleanup(int morph_size, int min_blob_area)
{
  if (morph_size < 0 || min_blob_area < 0)
    throw std::invalid_argument("morphology size and minimum blob area must not be negative");
  params_.morph_size = morph_size;
  params_.min_blob_area = min_blob_area;
  kernel_ = morph_size > 0 ? cv::getStructuringElement(cv::MORPH_ELLIPSE, {morph_size, morph_size})
                           : cv::Mat();
}

void BackgroundSubtractor::create()
{
  if (params_.method == BackgroundMethod::Mog2) {
    auto mog2 = cv::createBackgroundSubtractorMOG2(params_.history, params_.var_threshold,
                                                   params_.detect_shadows);
    mog2->setShadowThreshold(params_.shadow_threshold);
    model_ = mog2;
  } else {
    auto knn = cv::createBackgroundSubtractorKNN(params_.history, params_.var_threshold,
                                                 params_.detect_shadows);
    knn->setShadowThreshold(params_.shadow_threshold);
    model_ = knn;
  }
  frames_ = 0;
  background_at_ = -1;
}

void BackgroundSubtractor::reset()
{
  model_.release();
  frames_ = 0;
  background_at_ = -1;
}

void BackgroundSubtractor::apply(const cv::Mat &frame, cv::Mat &mask, std::vector<Blob> &blobs,
                                 bool keep_shadows)
{
  prepare(frame);
  model_->apply(frame, raw_, params_.learning_rate);
  ++frames_;
  if (tests_shadow_texture())
    restore_textured_shadows(frame);
  finish(mask, blobs, keep_shadows);
}

void BackgroundSubtractor::apply(const cv::Mat &frame, const std::vector<cv::Rect> &held,
                                 cv::Mat &mask, std::vector<Blob> &blobs, bool keep_shadows)
{
  prepare(frame);
  const cv::Rect whole(0, 0, frame.cols, frame.rows);
  held_.clear();
  for (const cv::Rect &r : held) {
    const cv::Rect clipped = r & whole;
    if (!clipped.empty())
      held_.push_back(clipped);
  }
  if (held_.empty() || frames_ == 0) { // nothing learned yet: there is no background to keep
    apply(frame, mask, blobs, keep_shadows);
    return;
  }
  // Learning pass on a copy of the frame whose held pixels show the model's own background: the
  // model learns the frame outside and only re-learns what it already has inside.
  refresh_background();
  frame.copyTo(composite_);
  for (const cv::Rect &r : held_)
    background_(r).copyTo(composite_(r));
  classify_held(frame); // before the learning pass, so that it sees the same model
  model_->apply(composite_, raw_, effective_learning_rate());
  ++frames_;
  for (const cv::Rect &r : held_)
    held_raw_(r).copyTo(raw_(r));
  if (tests_shadow_texture())
    restore_textured_shadows(frame);
  finish(mask, blobs, keep_shadows);
}

void BackgroundSubtractor::prepare(const cv::Mat &frame)
{
  if (frame.empty())
    throw std::invalid_argument("background subtraction needs a non-empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw std::invalid_argument("background subtraction needs an 8-bit gray or BGR frame");
  if (!model_ || frame.size() != size_ || frame.type() != type_) {
    size_ = frame.size();
    type_ = frame.type();
    create();
  }
}

double BackgroundSubtractor::effective_learning_rate() const
{
  if (params_.learning_rate >= 0)
    return params_.learning_rate;
  // OpenCV's automatic rate, 1 / min(2 n, history) with n counting this frame, computed here
  // because the held apply runs MOG2 twice per frame, which would double OpenCV's own count.
  return 1.0 /
         std::min(2.0 * static_cast<double>(frames_ + 1), static_cast<double>(params_.history));
}

void BackgroundSubtractor::classify_held(const cv::Mat &frame)
{
  if (params_.method == BackgroundMethod::Mog2) {
    // MOG2 with learning rate 0 changes no mode's weight, mean or variance (at most it swaps its
    // weakest mode for one of weight 0), so this is its exact learning-free classification.
    model_->apply(frame, held_raw_, 0.0);
    return;
  }
  // KNN cannot classify without learning (learning rate 0 divides by zero in its update
  // schedule, and every call writes samples), so compare with its background image instead.
  held_raw_.create(frame.size(), CV_8U);
  const int channels = frame.channels();
  const double threshold = params_.var_threshold;
  for (const cv::Rect &r : held_)
    for (int y = r.y; y < r.y + r.height; ++y) {
      const uchar *f = frame.ptr<uchar>(y) + r.x * channels;
      const uchar *b = background_.ptr<uchar>(y) + r.x * channels;
      uchar *out = held_raw_.ptr<uchar>(y) + r.x;
      for (int x = 0; x < r.width; ++x) {
        double d2 = 0;
        for (int c = 0; c < channels; ++c) {
          const double d = double(f[x * channels + c]) - double(b[x * channels + c]);
          d2 += d * d;
        }
        out[x] = d2 > threshold ? kMaskForeground : kMaskBackground;
      }
    }
}

void BackgroundSubtractor::refresh_background()
{
  // getBackgroundImage walks every pixel's mixture (it costs more than apply at 720p), and the
  // background moves slowly (learning rate at most a few per cent per frame once warm): a copy at
  // most kBackgroundRefreshFrames old serves the held pass and the shadow test alike.
  constexpr long kBackgroundRefreshFrames = 8;
  if (background_at_ >= 0 && frames_ - background_at_ < kBackgroundRefreshFrames &&
      background_.size() == size_)
    return;
  model_->getBackgroundImage(background_);
  background_at_ = frames_;
}

void BackgroundSubtractor::restore_textured_shadows(const cv::Mat &frame)
{
  // Tiles that hold shadow pixels, so that the correlation is computed only around them.
  constexpr int kTile = 32;
  const int tiles_x = (raw_.cols + kTile - 1) / kTile, tiles_y = (raw_.rows + kTile - 1) / kTile;
  shadow_tiles_.assign(static_cast<size_t>(tiles_x) * tiles_y, 0);
  bool any = false;
  for (int y = 0; y < raw_.rows; ++y) {
    const uchar *m = raw_.ptr<uchar>(y);
    char *row = &shadow_tiles_[static_cast<size_t>(y / kTile) * tiles_x];
    for (int x = 0; x < raw_.cols; ++x)
      if (m[x] == kMaskShadow) {
        row[x / kTile] = 1;
        any = true;
      }
  }
  if (!any)
    return;
  refresh_background();
  const int r = params_.shadow_window / 2, side = kTile + 2 * r;
  for (cv::Mat &g : tile_gray_)
    g.create(side, side, CV_8U);
  tile_product_.create(side, side, CV_32F);
  for (int k = 0; k < 2; ++k) {
    tile_sum_[k].create(side + 1, side + 1, CV_32S);
    tile_sqsum_[k].create(side + 1, side + 1, CV_64F);
  }
  tile_cross_.create(side + 1, side + 1, CV_64F);
  const cv::Rect whole(0, 0, raw_.cols, raw_.rows);
  const double min_var = params_.shadow_min_texture * params_.shadow_min_texture;
  const double min_corr = params_.shadow_min_correlation;
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      if (!shadow_tiles_[static_cast<size_t>(ty) * tiles_x + tx])
        continue;
      const cv::Rect tile = cv::Rect(tx * kTile, ty * kTile, kTile, kTile) & whole;
      const cv::Rect grown =
          cv::Rect(tile.x - r, tile.y - r, tile.width + 2 * r, tile.height + 2 * r) & whole;
      const cv::Rect local(0, 0, grown.width, grown.height);
      const cv::Rect local_sums(0, 0, grown.width + 1, grown.height + 1);
      // Views into the scratch tiles, so nothing is allocated; window sums from integral images.
      cv::Mat gray[2] = {frame(grown), background_(grown)};
      if (frame.channels() == 3)
        for (int k = 0; k < 2; ++k) {
          cv::Mat g = tile_gray_[k](local);
          cv::cvtColor(gray[k], g, cv::COLOR_BGR2GRAY);
          gray[k] = g;
        }
      cv::Mat sum[2], sqsum[2], product = tile_product_(local), cross = tile_cross_(local_sums);
      for (int k = 0; k < 2; ++k) {
        sum[k] = tile_sum_[k](local_sums);
        sqsum[k] = tile_sqsum_[k](local_sums);
        cv::integral(gray[k], sum[k], sqsum[k], CV_32S, CV_64F);
      }
      cv::multiply(gray[0], gray[1], product, 1, CV_32F);
      cv::integral(product, cross, CV_64F);
      for (int y = tile.y; y < tile.y + tile.height; ++y) {
        uchar *out = raw_.ptr<uchar>(y);
        // The window around (x, y), clipped to the frame, in the tile's integral coordinates.
        const int y0 = std::max(y - r, grown.y) - grown.y;
        const int y1 = std::min(y + r + 1, grown.y + grown.height) - grown.y;
        for (int x = tile.x; x < tile.x + tile.width; ++x) {
          if (out[x] != kMaskShadow)
            continue;
          const int x0 = std::max(x - r, grown.x) - grown.x;
          const int x1 = std::min(x + r + 1, grown.x + grown.width) - grown.x;
          auto window = [&](const cv::Mat &s, auto type) {
            using T = decltype(type);
            return double(s.at<T>(y1, x1)) - double(s.at<T>(y0, x1)) - double(s.at<T>(y1, x0)) +
                   double(s.at<T>(y0, x0));
          };
          const double n = double(x1 - x0) * (y1 - y0);
          const double mi = window(sum[0], int()) / n, mb = window(sum[1], int()) / n;
          const double var_b = window(sqsum[1], double()) / n - mb * mb;
          if (var_b < min_var)
            continue; // a flat background: shadow and cloth of its colour look alike
          const double var_i = window(sqsum[0], double()) / n - mi * mi;
          const double cov = window(cross, double()) / n - mi * mb;
          const double ncc = var_i > 0 ? cov / std::sqrt(var_i * var_b) : 0.0;
          if (ncc < min_corr)
            out[x] = kMaskForeground;
        }
      }
    }
}

void BackgroundSubtractor::finish(cv::Mat &mask, std::vector<Blob> &blobs, bool keep_shadows)
{
  // Shadows (127) are not foreground: threshold them away before the clean-up so that they do
  // not join people to their shadows.
  cv::threshold(raw_, mask, kMaskShadow, kMaskForeground, cv::THRESH_BINARY);
  if (!kernel_.empty()) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel_);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel_);
  }
  find_blobs(mask, params_.min_blob_area, blobs, labels_, stats_, centroids_);
  if (!keep_shadows || !params_.detect_shadows)
    return;
  // Shadows shown where the cleaned mask is background; in place, no temporary masks per frame.
  for (int y = 0; y < mask.rows; ++y) {
    const unsigned char *r = raw_.ptr<unsigned char>(y);
    unsigned char *m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (r[x] == kMaskShadow && m[x] == kMaskBackground)
        m[x] = kMaskShadow;
  }
}

void find_blobs(cv::Mat &mask, int min_area, std::vector<Blob> &blobs, cv::Mat &labels,
                cv::Mat &stats, cv::Mat &centroids)
{
  blobs.clear();
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  bool dropped = false;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) {
      dropped = true;
      continue;
    }
    Blob b;
    b.box = {stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
             stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)};
    b.area = area;
    b.centroid = {centroids.at<double>(i, 0), centroids.at<double>(i, 1)};
    blobs.push_back(b);
  }
  if (!dropped)
    return;
  // Clear the small components from the mask, touching only their boxes.
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_area)
      continue;
    const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                     stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
    cv::Mat m = mask(r);
    const cv::Mat l = labels(r);
    for (int y = 0; y < r.height; ++y) {
      unsigned char *mp = m.ptr<unsigned char>(y);
      const int *lp = l.ptr<int>(y);
      for (int x = 0; x < r.width; ++x)
        if (lp[x] == i)
          mp[x] = kMaskBackground;
    }
  }
}

} // namespace locomotion
