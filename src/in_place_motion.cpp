// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/in_place_motion.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

InPlaceMotion::InPlaceMotion(const InPlaceParams &params)
{
  set_params(params);
}

void InPlaceMotion::set_params(const InPlaceParams &params)
{
  if (params.min_frames < 0)
    throw std::invalid_argument("in-place motion: the frames a place must stay active must not be "
                                "negative (0 turns the finder off)");
  if (!(params.time_constant_frames >= 1 && std::isfinite(params.time_constant_frames)))
    throw std::invalid_argument("in-place motion: the activity's time constant must be at least "
                                "1 frame");
  if (params.lag_frames < 1 || params.lag_frames > 100)
    throw std::invalid_argument("in-place motion: the lag must be 1-100 frames");
  if (params.change_threshold < 0 || params.change_threshold > 254)
    throw std::invalid_argument("in-place motion: the change threshold must be 0-254 grey levels");
  if (!(params.min_activity > 0 && params.min_activity <= 1))
    throw std::invalid_argument("in-place motion: the minimum activity must be in (0, 1]");
  if (!(params.max_active_share > 0 && params.max_active_share <= 1) ||
      !(params.max_region_share > 0 && params.max_region_share <= 1))
    throw std::invalid_argument("in-place motion: frame shares must be in (0, 1]");
  const bool restart = params.min_frames != params_.min_frames ||
                       params.time_constant_frames != params_.time_constant_frames ||
                       params.change_threshold != params_.change_threshold ||
                       params.lag_frames != params_.lag_frames ||
                       params.min_activity != params_.min_activity;
  params_ = params;
  if (restart)
    reset();
}

void InPlaceMotion::reset()
{
  started_ = false;
  any_ = false;
}

void InPlaceMotion::update(const cv::Mat &frame)
{
  if (params_.min_frames == 0) {
    any_ = false;
    return;
  }
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw std::invalid_argument("in-place motion needs a non-empty 8-bit gray or BGR frame");
  if (frame.size() != size_ || frame.type() != type_) {
    size_ = frame.size();
    type_ = frame.type();
    const int rows = (size_.height + 1) / 2;
    // Closes the gaps between the limbs and between the head's moving outline and the body:
    // about 3 % of the frame's height.
    const int side = std::max(3, int(std::lround(0.03 * rows)) | 1);
    kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {side, side});
    started_ = false;
  }
  // Every second pixel of every second row: the envelope needs no more, and a quarter of the
  // pixels is a quarter of the cost.
  cv::resize(frame, small_, cv::Size((size_.width + 1) / 2, (size_.height + 1) / 2), 0, 0,
             cv::INTER_NEAREST);
  if (!started_) {
    started_ = true;
    any_ = false;
    past_.resize(size_t(params_.lag_frames));
    next_ = 0;
    seen_ = 0;
    activity_.create(small_.size(), CV_32F);
    activity_.setTo(0);
    duration_.create(small_.size(), CV_16U);
    duration_.setTo(0);
  }
  cv::Mat &lagged = past_[size_t(next_)]; // the frame lag_frames before, once there is one
  next_ = (next_ + 1) % params_.lag_frames;
  if (seen_ < params_.lag_frames) {
    ++seen_;
    cv::swap(lagged, small_);
    return;
  }
  cv::absdiff(small_, lagged, diff_);
  cv::swap(lagged, small_);
  if (diff_.channels() == 3) {
    // The largest channel difference: a limb of the ground's brightness but another colour.
    const int n = diff_.rows * diff_.cols;
    cv::reduce(diff_.reshape(1, n), largest_, 1, cv::REDUCE_MAX);
    changed_ = largest_.reshape(1, diff_.rows); // a header on the same pixels: no copy
  } else {
    diff_.copyTo(changed_);
  }
  cv::threshold(changed_, changed_, params_.change_threshold, 1, cv::THRESH_BINARY);
  cv::accumulateWeighted(changed_, activity_, 1.0 / params_.time_constant_frames);
  const float level = float(params_.min_activity);
  cv::compare(activity_, level, active_, cv::CMP_GE);
  any_ = false;
  if (cv::countNonZero(active_) > params_.max_active_share * double(active_.total())) {
    duration_.setTo(0); // the whole scene changes: nothing is in place
    return;
  }
  cv::add(duration_, cv::Scalar(1), duration_, active_); // saturates at 65535
  cv::compare(activity_, level, idle_, cv::CMP_LT);
  duration_.setTo(0, idle_);
  cv::compare(duration_, params_.min_frames, kept_, cv::CMP_GE);
  if (cv::countNonZero(kept_) == 0)
    return;
  cv::morphologyEx(kept_, kept_, cv::MORPH_CLOSE, kernel_);
  cv::findContours(kept_, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  filled_.create(kept_.size(), CV_8U);
  filled_.setTo(0);
  for (size_t i = 0; i < contours_.size(); ++i) {
    const cv::Rect box = cv::boundingRect(contours_[i]);
    if (box.width > params_.max_region_share * filled_.cols ||
        box.height > params_.max_region_share * filled_.rows)
      continue;
    cv::drawContours(filled_, contours_, int(i), cv::Scalar(255), cv::FILLED);
    any_ = true;
  }
  if (any_)
    cv::resize(filled_, region_, size_, 0, 0, cv::INTER_NEAREST);
}

} // namespace locomotion
