// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/background.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

namespace
{

// OpenCV's MOG2 defaults (modules/video/src/bgfg_gaussmix2.cpp), which the subtractor keeps.
constexpr int kMixtures = 5;
constexpr float kBackgroundRatio = 0.9f;        // TB: weight of the modes that make the background
constexpr float kVarThresholdGen = 3.0f * 3.0f; // Tg: squared distance that joins a mode
constexpr float kVarInit = 15.0f, kVarMin = 4.0f, kVarMax = 5 * kVarInit;
constexpr float kComplexityReduction = 0.05f; // CT
constexpr unsigned char kShadowValue = 127;

struct Gauss {
  float weight, variance;
};

// Whether data is a darker copy of one of the background modes (Prati et al., PAMI 2003).
template <int CN>
bool is_shadow(const float *data, int nmodes, const Gauss *g, const float *mean,
               const Mog2Model::Step &s)
{
  float total = 0;
  for (int m = 0; m < nmodes; ++m, mean += CN) {
    float num = 0.0f, den = 0.0f;
    for (int c = 0; c < CN; ++c) {
      num += data[c] * mean[c];
      den += mean[c] * mean[c];
    }
    if (den == 0)
      return false;
    if (num <= den && num >= s.tau * den) {
      const float a = num / den;
      float dist2a = 0.0f;
      for (int c = 0; c < CN; ++c) {
        const float d = a * mean[c] - data[c];
        dist2a += d * d;
      }
      if (dist2a < s.tb * g[m].variance * a * a)
        return true;
    }
    total += g[m].weight;
    if (total > s.big_tb)
      return false;
  }
  return false;
}

// One pixel's update and classification, in OpenCV's order of operations (so in its rounding):
// the modes in order of weight, the first that fits learns, weights decay and renormalise, and a
// new mode replaces the weakest when none fits. Returns the mask value when asked, else 0.
#if defined(__GNUC__)
#define LOCO_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define LOCO_ALWAYS_INLINE inline
#endif

template <int CN>
LOCO_ALWAYS_INLINE unsigned char update_pixel(const float *data, Gauss *g, float *mean,
                                              unsigned char &used, const Mog2Model::Step &s,
                                              bool want_mask)
{
  bool background = false, fits = false;
  int nmodes = used;
  float total = 0.f;
  float *mean_m = mean;
  float diff[CN];
  for (int mode = 0; mode < nmodes; ++mode, mean_m += CN) {
    float weight = s.alpha1 * g[mode].weight + s.prune;
    int swaps = 0;
    if (!fits) {
      const float var = g[mode].variance;
      float dist2 = 0.f;
      for (int c = 0; c < CN; ++c) {
        diff[c] = mean_m[c] - data[c];
        dist2 += diff[c] * diff[c];
      }
      if (total < s.big_tb && dist2 < s.tb * var)
        background = true;
      if (dist2 < s.tg * var) {
        fits = true;
        weight += s.alpha;
        const float k = s.alpha / weight;
        for (int c = 0; c < CN; ++c)
          mean_m[c] -= k * diff[c];
        float varnew = var + k * (dist2 - var);
        varnew = varnew < s.var_min ? s.var_min : varnew; // OpenCV's MAX and MIN, NaN alike
        varnew = varnew > s.var_max ? s.var_max : varnew;
        g[mode].variance = varnew;
        // Up past the modes it now outweighs (or equals).
        for (int i = mode; i > 0; --i) {
          if (weight < g[i - 1].weight)
            break;
          ++swaps;
          std::swap(g[i], g[i - 1]);
          for (int c = 0; c < CN; ++c)
            std::swap(mean[i * CN + c], mean[(i - 1) * CN + c]);
        }
      }
    }
    if (weight < -s.prune) {
      weight = 0.0f;
      --nmodes;
    }
    g[mode - swaps].weight = weight;
    total += weight;
  }
  float inv = 0.f;
  if (std::abs(total) > FLT_EPSILON)
    inv = 1.f / total;
  for (int mode = 0; mode < nmodes; ++mode)
    g[mode].weight *= inv;
  if (!fits && s.alpha > 0.f) {
    const int mode = nmodes == kMixtures ? kMixtures - 1 : nmodes++;
    if (nmodes == 1) {
      g[mode].weight = 1.f;
    } else {
      g[mode].weight = s.alpha;
      for (int i = 0; i < nmodes - 1; ++i)
        g[i].weight *= s.alpha1;
    }
    for (int c = 0; c < CN; ++c)
      mean[mode * CN + c] = data[c];
    g[mode].variance = s.var_init;
    for (int i = nmodes - 1; i > 0; --i) {
      if (s.alpha < g[i - 1].weight)
        break;
      std::swap(g[i], g[i - 1]);
      for (int c = 0; c < CN; ++c)
        std::swap(mean[i * CN + c], mean[(i - 1) * CN + c]);
    }
  }
  used = static_cast<unsigned char>(nmodes);
  if (!want_mask)
    return 0;
  return background                                             ? kMaskBackground
         : s.shadows && is_shadow<CN>(data, nmodes, g, mean, s) ? kShadowValue
                                                                : kMaskForeground;
}

// What a learning-free pass (rate 0) does to a pixel it does not need the class of. It leaves
// weights, means and variances as they are except that it renormalises the weights, and, where
// the weights are not strictly decreasing and positive, it may swap a fitting mode with an equal
// one above it, or (a fitting mode of weight 0) turn its mean to NaN: that rare case takes the
// full update.
template <int CN>
void settle_pixel(const float *data, Gauss *g, float *mean, unsigned char &used,
                  const Mog2Model::Step &still)
{
  const int nmodes = used;
  float total = 0.f;
  for (int m = 0; m < nmodes; ++m) {
    if (!(g[m].weight > 0) || (m > 0 && !(g[m].weight < g[m - 1].weight))) {
      update_pixel<CN>(data, g, mean, used, still, false);
      return;
    }
    total += g[m].weight;
  }
  if (nmodes == 0 || total == 1.f) // 1 / 1 changes no weight
    return;
  const float inv = std::abs(total) > FLT_EPSILON ? 1.f / total : 0.f;
  if (inv != 1.f)
    for (int m = 0; m < nmodes; ++m)
      g[m].weight *= inv;
}

} // namespace

Mog2Model::Mog2Model(int history, double var_threshold, bool detect_shadows,
                     double shadow_threshold)
    : history_(history > 0 ? history : 500),
      var_threshold_(var_threshold > 0 ? float(var_threshold) : 16.0f),
      detect_shadows_(detect_shadows), tau_(float(shadow_threshold))
{
}

void Mog2Model::initialize(cv::Size size, int type)
{
  const size_t pixels = size_t(size.area());
  const int channels = CV_MAT_CN(type);
  if (size != size_ || type != type_) {
    gauss_.assign(pixels * kMixtures * 2, 0.f);
    means_.assign(pixels * kMixtures * size_t(channels), 0.f);
  }
  modes_.assign(pixels, 0); // no mode in use: the rest is never read before it is written
  size_ = size;
  type_ = type;
  frames_ = 0;
}

Mog2Model::Step Mog2Model::begin(const cv::Mat &frame, double learning_rate)
{
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw std::invalid_argument("MOG2 needs an 8-bit gray or BGR frame");
  if (frames_ == 0 || learning_rate >= 1 || frame.size() != size_ || frame.type() != type_)
    initialize(frame.size(), frame.type());
  ++frames_;
  const double rate = learning_rate >= 0 && frames_ > 1
                          ? learning_rate
                          : 1. / double(std::min(2 * frames_, long(history_)));
  Step s;
  s.alpha = float(rate);
  s.alpha1 = 1.f - s.alpha;
  s.prune = float(-rate * double(kComplexityReduction));
  s.tb = var_threshold_;
  s.big_tb = kBackgroundRatio;
  s.tg = kVarThresholdGen;
  s.var_init = kVarInit;
  s.var_min = std::min(kVarMin, kVarMax);
  s.var_max = std::max(kVarMin, kVarMax);
  s.tau = tau_;
  s.shadows = detect_shadows_;
  return s;
}

template <int CN>
void Mog2Model::run(const cv::Mat &frame, const cv::Mat *background,
                    const std::vector<cv::Rect> *held, const Step &learn, const Step *still,
                    cv::Mat &mask)
{
  // learn.alpha < 0 marks a pass that only classifies the held pixels (no learning).
  const bool learning = learn.alpha >= 0;
  const int cols = frame.cols;
  cv::parallel_for_(
      cv::Range(0, frame.rows),
      [&](const cv::Range &range) {
        float px[CN];
        for (int y = range.start; y < range.end; ++y) {
          const unsigned char *f = frame.ptr<unsigned char>(y);
          unsigned char *out = mask.ptr<unsigned char>(y);
          const size_t first = size_t(y) * size_t(cols);
          Gauss *g = reinterpret_cast<Gauss *>(&gauss_[first * kMixtures * 2]);
          float *mean = &means_[first * kMixtures * CN];
          unsigned char *used = &modes_[first];
          if (!held) { // the plain pass
            for (int x = 0; x < cols; ++x, g += kMixtures, mean += kMixtures * CN) {
              for (int c = 0; c < CN; ++c)
                px[c] = float(f[x * CN + c]);
              out[x] = update_pixel<CN>(px, g, mean, used[x], learn, true);
            }
            continue;
          }
          const unsigned char *b = background->ptr<unsigned char>(y);
          const unsigned char *h = &held_map_[first];
          for (int x = 0; x < cols; ++x, g += kMixtures, mean += kMixtures * CN) {
            const bool is_held = h[x] != 0;
            if (still) {
              for (int c = 0; c < CN; ++c)
                px[c] = float(f[x * CN + c]);
              if (is_held)
                out[x] = update_pixel<CN>(px, g, mean, used[x], *still, true);
              else if (learning)
                settle_pixel<CN>(px, g, mean, used[x], *still);
            }
            if (!learning)
              continue;
            const unsigned char *src = is_held ? b + x * CN : f + x * CN;
            for (int c = 0; c < CN; ++c)
              px[c] = float(src[c]);
            const unsigned char v = update_pixel<CN>(px, g, mean, used[x], learn, !is_held);
            if (!is_held)
              out[x] = v;
          }
        }
      },
      double(frame.total()) / double(1 << 16));
}

void Mog2Model::apply(const cv::Mat &frame, cv::Mat &mask, double learning_rate)
{
  const Step learn = begin(frame, learning_rate);
  mask.create(frame.size(), CV_8U);
  if (frame.channels() == 3)
    run<3>(frame, nullptr, nullptr, learn, nullptr, mask);
  else
    run<1>(frame, nullptr, nullptr, learn, nullptr, mask);
}

void Mog2Model::apply_held(const cv::Mat &frame, const cv::Mat &background,
                           const std::vector<cv::Rect> &held, cv::Mat &mask, double learning_rate)
{
  if (frames_ == 0 || frame.size() != size_ || frame.type() != type_)
    throw std::invalid_argument("MOG2 held apply before the model has seen such a frame");
  if (background.size() != frame.size() || background.type() != frame.type())
    throw std::invalid_argument("MOG2 held apply needs a background like the frame");
  held_map_.assign(size_t(frame.total()), 0);
  const cv::Rect whole(0, 0, frame.cols, frame.rows);
  for (const cv::Rect &r0 : held) {
    const cv::Rect r = r0 & whole;
    for (int y = r.y; y < r.y + r.height; ++y)
      std::fill_n(&held_map_[size_t(y) * size_t(frame.cols) + size_t(r.x)], r.width, 1);
  }
  mask.create(frame.size(), CV_8U);
  const Step still = begin(frame, 0.0);
  auto pass = [&](const Step &learn, const Step *zero) {
    if (frame.channels() == 3)
      run<3>(frame, &background, &held, learn, zero, mask);
    else
      run<1>(frame, &background, &held, learn, zero, mask);
  };
  if (learning_rate >= 1) {
    // The learning pass restarts the model: classify the held pixels first, then learn.
    Step none = still;
    none.alpha = -1;
    pass(none, &still);
    pass(begin(frame, learning_rate), nullptr);
    return;
  }
  pass(begin(frame, learning_rate), &still);
}

void Mog2Model::background_image(cv::Mat &out) const
{
  if (type_ < 0)
    throw std::logic_error("MOG2 background image before any frame");
  out.create(size_, type_);
  const int channels = CV_MAT_CN(type_);
  for (int y = 0; y < size_.height; ++y) {
    unsigned char *o = out.ptr<unsigned char>(y);
    for (int x = 0; x < size_.width; ++x) {
      const size_t i = size_t(y) * size_t(size_.width) + size_t(x);
      const Gauss *g = reinterpret_cast<const Gauss *>(&gauss_[i * kMixtures * 2]);
      const float *mean = &means_[i * kMixtures * size_t(channels)];
      float acc[3] = {0.f, 0.f, 0.f}, total = 0.f;
      for (int m = 0; m < modes_[i]; ++m) {
        for (int c = 0; c < channels; ++c)
          acc[c] += g[m].weight * mean[m * channels + c];
        total += g[m].weight;
        if (total > kBackgroundRatio)
          break;
      }
      float inv = 0.f;
      if (std::abs(total) > FLT_EPSILON)
        inv = 1.f / total;
      for (int c = 0; c < channels; ++c)
        o[x * channels + c] = cv::saturate_cast<unsigned char>(acc[c] * inv);
    }
  }
}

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
  if (!(params_.cleanup_statures >= 0) || !(params_.small_person_area >= 0) ||
      !(params_.min_fitted_height >= 0))
    throw std::invalid_argument(
        "clean-up statures, small-person area and fitted height must not be negative");
  check_person_fit(params_.upright_shadow);
  if (!(params_.upright_trim >= 0 && params_.upright_trim < 1) ||
      !(params_.upright_max_height >= 0))
    throw std::invalid_argument("upright-shadow trim must be within [0, 1) and its maximum "
                                "height must not be negative");
  set_learning_rate(params_.learning_rate);
  set_cleanup(params_.morph_size, params_.min_blob_area);
  set_in_place(params_.in_place);
}

void BackgroundSubtractor::set_in_place(const InPlaceParams &params)
{
  in_place_.set_params(params);
  params_.in_place = params;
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
  fit_cleanup();
}

void BackgroundSubtractor::set_person_heights(const std::vector<float> &rows)
{
  person_heights_ = rows;
  fit_cleanup();
}

void BackgroundSubtractor::check_person_fit(double upright_shadow)
{
  if (!(upright_shadow >= 0 && upright_shadow <= 1))
    throw std::invalid_argument("upright shadow must be within [0, 1] of a person's height "
                                "(0: off)");
}

void BackgroundSubtractor::set_person_fit(bool fit_cleanup, double upright_shadow)
{
  check_person_fit(upright_shadow);
  params_.fit_cleanup = fit_cleanup;
  params_.upright_shadow = upright_shadow;
  this->fit_cleanup();
}

void BackgroundSubtractor::fit_cleanup()
{
  row_cleaned_.clear();
  row_min_area_.clear();
  kept_rows_ = 0;
  // Rows a run must be scanned over for restore_upright_shadows: to the last row whose person
  // it applies to and past it by the widest gap, so that a run going on below ends below and is
  // left alone there, as a scan of the whole frame would (0: none applies).
  upright_end_ = 0;
  for (size_t y = person_heights_.size(); y-- > 0;) {
    const double h = person_heights_[y];
    if (h >= params_.min_fitted_height && h < params_.upright_max_height) {
      upright_end_ = static_cast<int>(std::min(person_heights_.size(), y + 2 + size_t(0.1 * h)));
      break;
    }
  }
  if (person_heights_.empty() || !params_.fit_cleanup)
    return;
  const size_t n = person_heights_.size();
  row_cleaned_.assign(n, 1);
  row_min_area_.assign(n, params_.min_blob_area);
  for (size_t y = 0; y < n; ++y) {
    const double h = person_heights_[y];
    if (!(h >= params_.min_fitted_height))
      continue; // no ground seen there, or people too small to find: the settings as given
    if (params_.cleanup_statures > 0 && params_.morph_size > 0 &&
        h < params_.cleanup_statures * params_.morph_size) {
      row_cleaned_[y] = 0;
      kept_rows_ = static_cast<int>(std::min(n, y + 2));
    }
    if (params_.small_person_area > 0)
      row_min_area_[y] = std::min(params_.min_blob_area,
                                  static_cast<int>(std::ceil(params_.small_person_area * h * h)));
  }
}

void BackgroundSubtractor::create()
{
  model_.release();
  mog2_.reset();
  if (params_.method == BackgroundMethod::Mog2) {
    // OpenCV's MOG2, but with its model in reach (Mog2Model): the held apply needs one pass.
    mog2_ = std::make_unique<Mog2Model>(params_.history, params_.var_threshold,
                                        params_.detect_shadows, params_.shadow_threshold);
  } else {
    auto knn = cv::createBackgroundSubtractorKNN(params_.history, params_.var_threshold,
                                                 params_.detect_shadows);
    knn->setShadowThreshold(params_.shadow_threshold);
    model_ = knn;
  }
  knn_rng_state_ = cv::RNG().state;
  frames_ = 0;
  background_at_ = -1;
  in_place_.reset();
}

void BackgroundSubtractor::reset()
{
  model_.release();
  mog2_.reset();
  frames_ = 0;
  background_at_ = -1;
  in_place_.reset();
}

void BackgroundSubtractor::apply_knn(const cv::Mat &frame, double learning_rate)
{
  cv::RNG &rng = cv::theRNG();
  const uint64_t outer = rng.state;
  rng.state = knn_rng_state_;
  try {
    model_->apply(frame, raw_, learning_rate);
  } catch (...) {
    rng.state = outer;
    throw;
  }
  knn_rng_state_ = rng.state;
  rng.state = outer;
}

void BackgroundSubtractor::apply(const cv::Mat &frame, cv::Mat &mask, std::vector<Blob> &blobs,
                                 bool keep_shadows)
{
  prepare(frame);
  if (mog2_)
    mog2_->apply(frame, raw_, params_.learning_rate);
  else
    apply_knn(frame, params_.learning_rate);
  ++frames_;
  if (tests_shadow_texture())
    restore_textured_shadows(frame);
  finish(frame, mask, blobs, keep_shadows);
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
  if (mog2_) {
    // Both passes at once, each pixel's mixture read once; the frame's other pixels are only
    // renormalised by the learning-free pass, as OpenCV's would.
    mog2_->apply_held(frame, background_, held_, raw_, effective_learning_rate());
    ++frames_;
    if (tests_shadow_texture())
      restore_textured_shadows(frame);
    finish(frame, mask, blobs, keep_shadows);
    return;
  }
  frame.copyTo(composite_);
  for (const cv::Rect &r : held_)
    background_(r).copyTo(composite_(r));
  classify_held(frame); // before the learning pass, so that it sees the same model
  apply_knn(composite_, effective_learning_rate());
  ++frames_;
  for (const cv::Rect &r : held_)
    held_raw_(r).copyTo(raw_(r));
  if (tests_shadow_texture())
    restore_textured_shadows(frame);
  finish(frame, mask, blobs, keep_shadows);
}

void BackgroundSubtractor::prepare(const cv::Mat &frame)
{
  if (frame.empty())
    throw std::invalid_argument("background subtraction needs a non-empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw std::invalid_argument("background subtraction needs an 8-bit gray or BGR frame");
  if ((!model_ && !mog2_) || frame.size() != size_ || frame.type() != type_) {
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
  if (mog2_)
    mog2_->background_image(background_);
  else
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

void BackgroundSubtractor::restore_upright_shadows()
{
  // Row by row with a run open per column, so that the mask is read in memory order; only the
  // few upright runs are then walked down their columns.
  column_runs_.assign(static_cast<size_t>(raw_.cols), ColumnRun{});
  upright_runs_.clear();
  const double k = params_.upright_shadow;
  auto close = [&](int x, const ColumnRun &run) {
    const double h = person_heights_[static_cast<size_t>(run.last)];
    if (!(h >= params_.min_fitted_height) || !(h < params_.upright_max_height))
      return; // no ground seen there, people too small to tell from noise, or large people
    if (run.last - run.top + 1 >= k * h && run.shadows >= k * h)
      upright_runs_.emplace_back(
          x, run.top, run.last - static_cast<int>(std::lround(params_.upright_trim * h)));
  };
  for (int y = 0; y < upright_end_; ++y) {
    const uchar *m = raw_.ptr<uchar>(y);
    const int max_gap =
        std::max(1, static_cast<int>(0.1 * person_heights_[static_cast<size_t>(y)]));
    for (int x = 0; x < raw_.cols; ++x) {
      if (m[x] == kMaskBackground)
        continue;
      ColumnRun &run = column_runs_[static_cast<size_t>(x)];
      if (run.last < 0 || y - run.last > max_gap + 1) {
        if (run.last >= 0)
          close(x, run);
        run = ColumnRun{y, y, 0};
      }
      run.last = y;
      run.shadows += m[x] == kMaskShadow;
    }
  }
  for (int x = 0; x < raw_.cols; ++x)
    if (column_runs_[static_cast<size_t>(x)].last >= 0)
      close(x, column_runs_[static_cast<size_t>(x)]);
  for (const cv::Vec3i &r : upright_runs_)
    for (int y = r[1]; y <= r[2]; ++y) {
      uchar &v = raw_.at<uchar>(y, r[0]);
      if (v == kMaskShadow)
        v = kMaskForeground;
    }
}

void BackgroundSubtractor::finish(const cv::Mat &frame, cv::Mat &mask, std::vector<Blob> &blobs,
                                  bool keep_shadows)
{
  if (params_.detect_shadows && params_.upright_shadow > 0 && upright_end_ > 0 &&
      person_heights_.size() == static_cast<size_t>(raw_.rows))
    restore_upright_shadows();
  // Shadows (127) are not foreground: threshold them away before the clean-up so that they do
  // not join people to their shadows.
  cv::threshold(raw_, mask, kMaskShadow, kMaskForeground, cv::THRESH_BINARY);
  // Person heights for another frame size (set before a resize) are not this frame's.
  const bool fitted = row_min_area_.size() == static_cast<size_t>(mask.rows);
  if (!kernel_.empty()) {
    const bool keep_small = fitted && kept_rows_ > 0;
    if (keep_small)
      mask.rowRange(0, kept_rows_).copyTo(uncleaned_);
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel_);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel_);
    if (keep_small)
      keep_small_regions(mask);
  }
  in_place_.update(frame);
  if (in_place_.any())
    cv::max(mask, in_place_.region(), mask);
  // find_blobs reads row_min_area_ only when it has a value per row of this mask (fitted).
  find_blobs(mask, params_.min_blob_area, row_min_area_, blobs, labels_, stats_, centroids_);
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

void BackgroundSubtractor::keep_small_regions(cv::Mat &mask)
{
  // A region's bottom row is where its feet would be: that row's person tells its size (rows
  // above it see farther ground, and smaller people, than the one whose body covers them).
  // Only the kept rows are labelled: a region cut off at their last row has its bottom there,
  // in a cleaned row, and is left as cleaned, as it would be whole.
  const int n = cv::connectedComponentsWithStats(uncleaned_, kept_labels_, kept_stats_,
                                                 kept_centroids_, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    const cv::Rect r(
        kept_stats_.at<int>(i, cv::CC_STAT_LEFT), kept_stats_.at<int>(i, cv::CC_STAT_TOP),
        kept_stats_.at<int>(i, cv::CC_STAT_WIDTH), kept_stats_.at<int>(i, cv::CC_STAT_HEIGHT));
    if (row_cleaned_[static_cast<size_t>(r.y + r.height - 1)])
      continue;
    // Inside its box: its own pixels as found, the background around them as found too (no
    // closing); other regions' pixels as cleaned.
    for (int y = r.y; y < r.y + r.height; ++y) {
      uchar *m = mask.ptr<uchar>(y);
      const int *l = kept_labels_.ptr<int>(y);
      for (int x = r.x; x < r.x + r.width; ++x)
        if (l[x] == i)
          m[x] = kMaskForeground;
        else if (l[x] == 0)
          m[x] = kMaskBackground;
    }
  }
}

void find_blobs(cv::Mat &mask, int min_area, std::vector<Blob> &blobs, cv::Mat &labels,
                cv::Mat &stats, cv::Mat &centroids)
{
  static const std::vector<int> same_everywhere;
  find_blobs(mask, min_area, same_everywhere, blobs, labels, stats, centroids);
}

void find_blobs(cv::Mat &mask, int min_area, const std::vector<int> &row_min_area,
                std::vector<Blob> &blobs, cv::Mat &labels, cv::Mat &stats, cv::Mat &centroids)
{
  blobs.clear();
  const bool per_row = row_min_area.size() == static_cast<size_t>(mask.rows);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  auto needed = [&](int i) {
    if (!per_row)
      return min_area;
    const int bottom = stats.at<int>(i, cv::CC_STAT_TOP) + stats.at<int>(i, cv::CC_STAT_HEIGHT) - 1;
    return row_min_area[static_cast<size_t>(bottom)];
  };
  bool dropped = false;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < needed(i)) {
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
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= needed(i))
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
