// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/overlay_canvas.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// Fractional bits of drawing coordinates: sub-pixel positions survive the chroma's half scale.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;

// A frame position in a plane sampled every `sub` frame pixels (pixel centres kept aligned),
// as fixed point with kShift fractional bits.
cv::Point fixed(cv::Point2f p, int sub)
{
  const double s = 1.0 / sub;
  return {cvRound(((p.x + 0.5) * s - 0.5) * kOne), cvRound(((p.y + 0.5) * s - 0.5) * kOne)};
}

int stroke(double thickness, int sub)
{
  return std::max(1, int(std::lround(thickness / sub)));
}

void check_8bit(const cv::Mat &m, int channels, const char *what)
{
  if (m.empty() || m.depth() != CV_8U || m.channels() != channels)
    throw std::invalid_argument(std::string("overlay canvas: the ") + what + " plane must be a " +
                                "non-empty 8-bit image with " + std::to_string(channels) +
                                " channel(s)");
}

void check_packed(const cv::Mat &m)
{
  if (m.empty() || m.depth() != CV_8U || (m.channels() != 3 && m.channels() != 4))
    throw std::invalid_argument("overlay canvas: a packed RGB plane must be 8-bit with 3 or 4 "
                                "channels (RGB, RGBx, RGBA, or the BGR orders)");
}

void check_half(const cv::Mat &luma, const cv::Mat &chroma, const char *what)
{
  if (chroma.cols != (luma.cols + 1) / 2 || chroma.rows != (luma.rows + 1) / 2)
    throw std::invalid_argument(std::string("overlay canvas: the ") + what + " plane is " +
                                std::to_string(chroma.cols) + "x" + std::to_string(chroma.rows) +
                                " but 4:2:0 chroma of a " + std::to_string(luma.cols) + "x" +
                                std::to_string(luma.rows) + " frame is half its size");
}

} // namespace

cv::Vec3d rgb_to_ycbcr(const Rgb &c, const YuvEncoding &e)
{
  // Written out because OpenCV's conversions know only BT.601 (and its ranges are fixed per
  // code), while GStreamer frames may carry BT.709 or BT.2020 and either range.
  const double r = c.r / 255.0, g = c.g / 255.0, b = c.b / 255.0;
  const double y = e.kr * r + (1.0 - e.kr - e.kb) * g + e.kb * b;
  const double cb = (b - y) / (2.0 * (1.0 - e.kb));
  const double cr = (r - y) / (2.0 * (1.0 - e.kr));
  if (e.full_range)
    return {255.0 * y, 128.0 + 255.0 * cb, 128.0 + 255.0 * cr};
  return {16.0 + 219.0 * y, 128.0 + 224.0 * cb, 128.0 + 224.0 * cr};
}

Canvas Canvas::make(std::initializer_list<Plane> planes, const YuvEncoding &encoding)
{
  Canvas c;
  for (const Plane &p : planes)
    c.planes_[size_t(c.n_planes_++)] = p;
  c.encoding_ = encoding;
  return c;
}

Canvas Canvas::bgr(const cv::Mat &plane)
{
  check_packed(plane);
  return make({{plane, PlaneKind::Bgr, 1}}, {});
}

Canvas Canvas::rgb(const cv::Mat &plane)
{
  check_packed(plane);
  return make({{plane, PlaneKind::Rgb, 1}}, {});
}

Canvas Canvas::gray(const cv::Mat &y, const YuvEncoding &encoding)
{
  check_8bit(y, 1, "luma");
  return make({{y, PlaneKind::Luma, 1}}, encoding);
}

Canvas Canvas::yuv420_planar(const cv::Mat &y, const cv::Mat &u, const cv::Mat &v,
                             const YuvEncoding &encoding)
{
  check_8bit(y, 1, "Y");
  check_8bit(u, 1, "U");
  check_8bit(v, 1, "V");
  check_half(y, u, "U");
  check_half(y, v, "V");
  return make({{y, PlaneKind::Luma, 1}, {u, PlaneKind::Cb, 2}, {v, PlaneKind::Cr, 2}}, encoding);
}

Canvas Canvas::yuv420_semi_planar(const cv::Mat &y, const cv::Mat &uv, const YuvEncoding &encoding)
{
  check_8bit(y, 1, "Y");
  check_8bit(uv, 2, "UV");
  check_half(y, uv, "UV");
  return make({{y, PlaneKind::Luma, 1}, {uv, PlaneKind::CbCr, 2}}, encoding);
}

cv::Scalar Canvas::value(const Rgb &c, PlaneKind kind) const
{
  switch (kind) {
  case PlaneKind::Bgr:
    return {c.b, c.g, c.r, 255};
  case PlaneKind::Rgb:
    return {c.r, c.g, c.b, 255};
  default:
    break;
  }
  const cv::Vec3d ycc = rgb_to_ycbcr(c, encoding_);
  switch (kind) {
  case PlaneKind::Luma:
    return {ycc[0]};
  case PlaneKind::Cb:
    return {ycc[1]};
  case PlaneKind::Cr:
    return {ycc[2]};
  default:
    return {ycc[1], ycc[2]};
  }
}

void Canvas::line(cv::Point2f a, cv::Point2f b, const Rgb &colour, double thickness)
{
  for (int i = 0; i < n_planes_; ++i) {
    Plane &p = planes_[size_t(i)];
    cv::line(p.mat, fixed(a, p.subsampling), fixed(b, p.subsampling), value(colour, p.kind),
             stroke(thickness, p.subsampling), cv::LINE_AA, kShift);
  }
}

void Canvas::arrow(cv::Point2f from, cv::Point2f to, const Rgb &colour, double thickness,
                   double tip)
{
  for (int i = 0; i < n_planes_; ++i) {
    Plane &p = planes_[size_t(i)];
    cv::arrowedLine(p.mat, fixed(from, p.subsampling), fixed(to, p.subsampling),
                    value(colour, p.kind), stroke(thickness, p.subsampling), cv::LINE_AA, kShift,
                    tip);
  }
}

void Canvas::circle(cv::Point2f centre, double radius, const Rgb &colour, double thickness)
{
  for (int i = 0; i < n_planes_; ++i) {
    Plane &p = planes_[size_t(i)];
    const int t = thickness < 0 ? cv::FILLED : stroke(thickness, p.subsampling);
    cv::circle(p.mat, fixed(centre, p.subsampling), cvRound(radius / p.subsampling * kOne),
               value(colour, p.kind), t, cv::LINE_AA, kShift);
  }
}

void Canvas::rectangle(const cv::Rect2f &rect, const Rgb &colour, double thickness)
{
  for (int i = 0; i < n_planes_; ++i) {
    Plane &p = planes_[size_t(i)];
    const int t = thickness < 0 ? cv::FILLED : stroke(thickness, p.subsampling);
    // Filled areas cover whole plane pixels: no blending at the edges of label backgrounds.
    const int type = thickness < 0 ? cv::LINE_8 : cv::LINE_AA;
    // The rectangle covers pixels x .. x + width - 1 (OpenCV's second corner is inclusive).
    const cv::Point2f last = rect.br() - cv::Point2f(1, 1);
    cv::rectangle(p.mat, fixed(rect.tl(), p.subsampling), fixed(last, p.subsampling),
                  value(colour, p.kind), t, type, kShift);
  }
}

void Canvas::text(const std::string &text, cv::Point2f origin, double font_scale, int thickness,
                  const Rgb &colour)
{
  for (int i = 0; i < n_planes_; ++i) {
    Plane &p = planes_[size_t(i)];
    // putText has no sub-pixel origin: round at the plane's scale.
    const cv::Point o(cvRound(origin.x / p.subsampling), cvRound(origin.y / p.subsampling));
    cv::putText(p.mat, text, o, cv::FONT_HERSHEY_SIMPLEX, font_scale / p.subsampling,
                value(colour, p.kind), std::max(1, thickness / p.subsampling), cv::LINE_AA);
  }
}

void Canvas::fill(const Rgb &colour)
{
  for (int i = 0; i < n_planes_; ++i)
    planes_[size_t(i)].mat.setTo(value(colour, planes_[size_t(i)].kind));
}

void Canvas::tint(const cv::Mat &mask, int threshold, const Rgb &colour, double alpha,
                  TintScratch &s)
{
  if (mask.empty() || mask.type() != CV_8UC1)
    throw std::invalid_argument("overlay canvas: a tint mask must be a non-empty 8-bit "
                                "single-channel image");
  cv::compare(mask, threshold, s.foreground, cv::CMP_GE);
  for (int i = 0; i < n_planes_; ++i) {
    Plane &p = planes_[size_t(i)];
    const auto k = size_t(i);
    cv::resize(s.foreground, s.plane_mask[k], p.mat.size(), 0, 0, cv::INTER_NEAREST);
    s.solid[k].create(p.mat.size(), p.mat.type());
    s.solid[k].setTo(value(colour, p.kind));
    cv::addWeighted(p.mat, 1.0 - alpha, s.solid[k], alpha, 0.0, s.blend[k]);
    s.blend[k].copyTo(p.mat, s.plane_mask[k]);
  }
}

} // namespace locomotion
