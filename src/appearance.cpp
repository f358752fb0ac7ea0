// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/appearance.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

double Appearance::distance(const Appearance &other) const
{
  double sum = 0;
  int parts = 0;
  for (int k = 0; k < kParts; ++k) {
    if (part_pixels[size_t(k)] == 0 || other.part_pixels[size_t(k)] == 0)
      continue;
    double overlap = 0;
    for (int i = 0; i < kBins; ++i)
      overlap +=
          std::sqrt(double(bins[size_t(k)][size_t(i)]) * double(other.bins[size_t(k)][size_t(i)]));
    sum += std::sqrt(std::max(0.0, 1 - overlap));
    ++parts;
  }
  return parts > 0 ? sum / parts : 0.0;
}

void Appearance::blend(const Appearance &newer, double rate)
{
  for (int k = 0; k < kParts; ++k) {
    if (newer.part_pixels[size_t(k)] == 0)
      continue;
    if (part_pixels[size_t(k)] == 0)
      bins[size_t(k)] = newer.bins[size_t(k)];
    else
      for (int i = 0; i < kBins; ++i)
        bins[size_t(k)][size_t(i)] +=
            float(rate) * (newer.bins[size_t(k)][size_t(i)] - bins[size_t(k)][size_t(i)]);
    part_pixels[size_t(k)] = newer.part_pixels[size_t(k)];
  }
  pixels = part_pixels[0] + part_pixels[1];
}

Appearance AppearanceMeter::measure(const cv::Mat &frame, const cv::Mat &mask, double mask_scale,
                                    const cv::Rect &frame_box, int step)
{
  if (frame.type() != CV_8UC3 && frame.type() != CV_8UC4)
    throw std::invalid_argument("appearance: the frame must be 8-bit BGR or BGRA");
  if (!(mask_scale > 0) || step < 1)
    throw std::invalid_argument("appearance: mask scale and step must be positive");
  Appearance out;
  const int trim = frame_box.height / 8;
  const cv::Rect body(frame_box.x, frame_box.y + trim, frame_box.width,
                      frame_box.height - 2 * trim);
  const cv::Rect r = body & cv::Rect(0, 0, frame.cols, frame.rows);
  if (r.empty() || mask.empty())
    return out;
  // Only the box is converted (OpenCV's HSV: hue 0-179, saturation and value 0-255), into a
  // buffer that only grows, so that a stream allocates nothing once its people have been seen.
  if (hsv_buffer_.rows < r.height || hsv_buffer_.cols < r.width)
    hsv_buffer_.create(std::max(r.height, hsv_buffer_.rows), std::max(r.width, hsv_buffer_.cols),
                       CV_8UC3);
  cv::Mat hsv = hsv_buffer_(cv::Rect(0, 0, r.width, r.height));
  cv::cvtColor(frame(r), hsv, cv::COLOR_BGR2HSV);
  // Rows of the frame from which on the legs are counted.
  const int legs_from = frame_box.y + frame_box.height / 2;
  for (int y = 0; y < r.height; y += step) {
    const size_t part = r.y + y >= legs_from ? 1 : 0;
    const int my = std::min(mask.rows - 1, int((r.y + y + 0.5) / mask_scale));
    const unsigned char *m = mask.ptr<unsigned char>(my);
    const cv::Vec3b *p = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < r.width; x += step) {
      const int mx = std::min(mask.cols - 1, int((r.x + x + 0.5) / mask_scale));
      if (m[mx] != 255)
        continue;
      const int h = p[x][0] * Appearance::kHueBins / 180;
      const int s = p[x][1] * Appearance::kSatBins / 256;
      const int v = p[x][2] * Appearance::kValBins / 256;
      out.bins[part][size_t((h * Appearance::kSatBins + s) * Appearance::kValBins + v)] += 1;
      ++out.part_pixels[part];
    }
  }
  for (size_t k = 0; k < size_t(Appearance::kParts); ++k)
    if (out.part_pixels[k] > 0)
      for (float &b : out.bins[k])
        b /= float(out.part_pixels[k]);
  out.pixels = out.part_pixels[0] + out.part_pixels[1];
  return out;
}

} // namespace locomotion
