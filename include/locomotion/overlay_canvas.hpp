// SPDX-License-Identifier: LGPL-2.1-or-later
// A drawing surface over a video frame's own planes (packed RGB, planar or semi-planar YUV 4:2:0,
// gray), so overlays draw in place without converting or copying the frame.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>

namespace locomotion
{

// A colour as red, green and blue, 0-255 each.
struct Rgb {
  double r = 0, g = 0, b = 0;
};

// How a YUV frame encodes colour: the matrix's luma weights of red and blue, and the range.
struct YuvEncoding {
  double kr = 0.299, kb = 0.114; // BT.601 by default
  bool full_range = false;       // false: Y 16-235, Cb/Cr 16-240
};

// Y, Cb and Cr (0-255, the encoding's range) of an RGB colour.
cv::Vec3d rgb_to_ycbcr(const Rgb &colour, const YuvEncoding &encoding);

// What one plane of a frame holds.
enum class PlaneKind {
  Bgr,  // packed B, G, R (and a 4th byte: x or alpha, written as 255)
  Rgb,  // packed R, G, B (and x or alpha)
  Luma, // Y
  Cb,   // U
  Cr,   // V
  CbCr, // interleaved U, V (NV12)
};

// Scratch images that Canvas::tint keeps between frames (one set per plane).
struct TintScratch {
  cv::Mat foreground;
  std::array<cv::Mat, 3> plane_mask, solid, blend;
};

// Draws on a frame's planes at once: each primitive is drawn on every plane at that plane's
// scale, in the colour's value for that plane. Coordinates are pixels of the full frame.
class Canvas
{
public:
  // Packed 8-bit BGR or BGRx/BGRA (3 or 4 channels); throws std::invalid_argument otherwise.
  static Canvas bgr(const cv::Mat &plane);
  // Packed 8-bit RGB or RGBx/RGBA (3 or 4 channels).
  static Canvas rgb(const cv::Mat &plane);
  // One 8-bit luma plane (gray formats: full range).
  static Canvas gray(const cv::Mat &y, const YuvEncoding &encoding = {0.299, 0.114, true});
  // I420/YV12: full-size Y, and U and V at half width and height.
  static Canvas yuv420_planar(const cv::Mat &y, const cv::Mat &u, const cv::Mat &v,
                              const YuvEncoding &encoding = {});
  // NV12: full-size Y and a half-size interleaved CV_8UC2 UV plane.
  static Canvas yuv420_semi_planar(const cv::Mat &y, const cv::Mat &uv,
                                   const YuvEncoding &encoding = {});

  // Size of the full frame.
  cv::Size size() const { return planes_[0].mat.size(); }

  // An anti-aliased line of `thickness` frame pixels.
  void line(cv::Point2f a, cv::Point2f b, const Rgb &colour, double thickness);
  // An anti-aliased arrow from `from` to `to`; tip is the head's length as a fraction of it.
  void arrow(cv::Point2f from, cv::Point2f to, const Rgb &colour, double thickness, double tip);
  // A circle outline, or a filled disc when thickness < 0.
  void circle(cv::Point2f centre, double radius, const Rgb &colour, double thickness);
  // A rectangle outline, or a filled rectangle when thickness < 0.
  void rectangle(const cv::Rect2f &rect, const Rgb &colour, double thickness);
  // Text (cv::FONT_HERSHEY_SIMPLEX) with its baseline starting at `origin`.
  void text(const std::string &text, cv::Point2f origin, double font_scale, int thickness,
            const Rgb &colour);
  // The whole frame in one colour.
  void fill(const Rgb &colour);
  // Blends `colour` with weight alpha into the pixels where mask (CV_8UC1 of any size, stretched
  // over the frame) is at least `threshold`.
  void tint(const cv::Mat &mask, int threshold, const Rgb &colour, double alpha,
            TintScratch &scratch);

private:
  struct Plane {
    cv::Mat mat;
    PlaneKind kind = PlaneKind::Luma;
    int subsampling = 1; // frame pixels per plane pixel along x and y
  };
  static Canvas make(std::initializer_list<Plane> planes, const YuvEncoding &encoding);
  cv::Scalar value(const Rgb &colour, PlaneKind kind) const;

  std::array<Plane, 3> planes_;
  int n_planes_ = 0;
  YuvEncoding encoding_;
};

} // namespace locomotion
