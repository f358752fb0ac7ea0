#include "locomotion/background.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>

#include <algorithm>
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
}

void BackgroundSubtractor::reset()
{
  model_.release();
  frames_ = 0;
}

void BackgroundSubtractor::apply(const cv::Mat &frame, cv::Mat &mask, std::vector<Blob> &blobs,
                                 bool keep_shadows)
{
  prepare(frame);
  model_->apply(frame, raw_, params_.learning_rate);
  ++frames_;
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
    model_->apply(frame, raw_, params_.learning_rate);
    ++frames_;
    finish(mask, blobs, keep_shadows);
    return;
  }
  // Learning pass on a copy of the frame whose held pixels show the model's own background: the
  // model learns the frame outside and only re-learns what it already has inside.
  model_->getBackgroundImage(background_);
  frame.copyTo(composite_);
  for (const cv::Rect &r : held_)
    background_(r).copyTo(composite_(r));
  classify_held(frame); // before the learning pass, so that it sees the same model
  model_->apply(composite_, raw_, effective_learning_rate());
  ++frames_;
  for (const cv::Rect &r : held_)
    held_raw_(r).copyTo(raw_(r));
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
