#include "locomotion/background.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>

#include <stdexcept>

namespace locomotion
{

BackgroundSubtractor::BackgroundSubtractor(const BackgroundParams &params) : params_(params)
{
  if (params_.history < 1)
    throw std::invalid_argument("background history must be at least 1 frame");
  if (params_.var_threshold <= 0)
    throw std::invalid_argument("background variance threshold must be positive");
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
  if (params_.method == BackgroundMethod::Mog2)
    model_ = cv::createBackgroundSubtractorMOG2(params_.history, params_.var_threshold,
                                                params_.detect_shadows);
  else
    model_ = cv::createBackgroundSubtractorKNN(params_.history, params_.var_threshold,
                                               params_.detect_shadows);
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
  if (frame.empty())
    throw std::invalid_argument("background subtraction needs a non-empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw std::invalid_argument("background subtraction needs an 8-bit gray or BGR frame");
  if (!model_ || frame.size() != size_ || frame.type() != type_) {
    size_ = frame.size();
    type_ = frame.type();
    create();
  }
  model_->apply(frame, raw_, params_.learning_rate);
  ++frames_;

  // Shadows (127) are not foreground: threshold them away before the clean-up so that they do
  // not join people to their shadows.
  cv::threshold(raw_, mask, kMaskShadow, kMaskForeground, cv::THRESH_BINARY);
  if (!kernel_.empty()) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel_);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel_);
  }
  find_blobs(mask, params_.min_blob_area, blobs, labels_, stats_, centroids_);
  if (keep_shadows && params_.detect_shadows)
    mask.setTo(kMaskShadow, (raw_ == kMaskShadow) & (mask == kMaskBackground));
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
