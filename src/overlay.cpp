// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace locomotion
{

namespace
{

// Points further off the frame than this are treated as garbage (OpenCV's fixed-point drawing
// would overflow long before infinity).
constexpr float kFarOff = 1e5f;

bool drawable(cv::Point2f p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::abs(p.x) < kFarOff &&
         std::abs(p.y) < kFarOff;
}

} // namespace

OverlayStyle overlay_style(int frame_height, double line_width)
{
  if (frame_height <= 0)
    throw std::invalid_argument("overlay_style: frame height must be positive, got " +
                                std::to_string(frame_height));
  if (!(line_width >= 0))
    throw std::invalid_argument("overlay_style: line width must be 0 (automatic) or positive");
  OverlayStyle s;
  // One pixel at 240 lines, two at 480, four at 1080.
  s.line_width = line_width > 0 ? line_width : std::max(1.0, std::round(frame_height / 270.0));
  // Text about 3% of the frame high, never below what Hershey glyphs need to stay readable.
  s.text_height = std::max(9, int(std::lround(frame_height * 0.03)));
  s.font_thickness = std::max(1, int(std::lround(s.text_height / 14.0)));
  s.font_scale =
      cv::getFontScaleFromHeight(cv::FONT_HERSHEY_SIMPLEX, s.text_height, s.font_thickness);
  s.padding = std::max(2, s.text_height / 4);
  return s;
}

Rgb track_colour(int id)
{
  // The golden ratio's fractional part spreads successive hues evenly round the wheel.
  const double golden = 0.6180339887498949;
  const double hue = std::fmod(0.1 + id * golden, 1.0);
  // OpenCV converts HSV (hue in degrees for float images) on stack storage: no allocation.
  cv::Vec3f hsv(float((hue < 0 ? hue + 1.0 : hue) * 360.0), 0.85f, 1.0f), rgb;
  cv::Mat in(1, 1, CV_32FC3, &hsv), out(1, 1, CV_32FC3, &rgb);
  cv::cvtColor(in, out, cv::COLOR_HSV2RGB);
  return {rgb[0] * 255.0, rgb[1] * 255.0, rgb[2] * 255.0};
}

Rgb text_colour_on(const Rgb &bg)
{
  const double luma = 0.299 * bg.r + 0.587 * bg.g + 0.114 * bg.b;
  return luma > 140 ? Rgb{0, 0, 0} : Rgb{255, 255, 255};
}

void overlay_label(const OverlayPerson &p, std::string &out)
{
  char buf[64];
  if (!p.has_state)
    std::snprintf(buf, sizeof buf, "%d", p.id);
  else if (p.mode == Mode::Stand)
    std::snprintf(buf, sizeof buf, "%d stand %.2f", p.id, p.confidence);
  else if (p.cadence > 0)
    std::snprintf(buf, sizeof buf, "%d %s %c%d %.2f %.0f/min", p.id, mode_name(p.mode),
                  mode_info(p.mode).letter, p.phase + 1, p.confidence, p.cadence);
  else
    std::snprintf(buf, sizeof buf, "%d %s %c%d %.2f", p.id, mode_name(p.mode),
                  mode_info(p.mode).letter, p.phase + 1, p.confidence);
  out.assign(buf);
}

cv::Rect label_rect(const cv::Rect2f &box, cv::Size text, int baseline, cv::Size frame, int padding)
{
  const int w = text.width + 2 * padding, h = text.height + baseline + 2 * padding;
  int x = int(std::floor(box.x));
  int y = int(std::floor(box.y)) - h;
  if (y < 0)
    y = int(std::floor(box.y)); // no room above: just inside the box's top
  x = std::clamp(x, 0, std::max(0, frame.width - w));
  y = std::clamp(y, 0, std::max(0, frame.height - h));
  return {x, y, w, h};
}

void draw_box(Canvas &canvas, const OverlayPerson &p, const OverlayStyle &style)
{
  if (!p.has_box || !drawable(p.box.tl()) || !drawable(p.box.br()))
    return;
  canvas.rectangle(p.box, track_colour(p.id), style.line_width);
}

void draw_label(Canvas &canvas, const OverlayPerson &p, const OverlayStyle &style,
                std::string &label)
{
  cv::Rect2f anchor = p.box;
  if (!p.has_box) {
    // Without a box the label goes above the head of the pose.
    if (!p.has_pose)
      return;
    const cv::Point2f head = p.joints2d[size_t(Joint::Head)];
    anchor = cv::Rect2f(head.x, head.y, 1, 1);
  }
  if (!drawable(anchor.tl()))
    return;
  overlay_label(p, label);
  int baseline = 0;
  const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, style.font_scale,
                                        style.font_thickness, &baseline);
  const cv::Rect r = label_rect(anchor, text, baseline, canvas.size(), style.padding);
  const Rgb bg = track_colour(p.id);
  canvas.rectangle(cv::Rect2f(r), bg, -1);
  const cv::Point2f origin(float(r.x + style.padding), float(r.y + style.padding + text.height));
  canvas.text(label, origin, style.font_scale, style.font_thickness, text_colour_on(bg));
}

void draw_skeleton(Canvas &canvas, const OverlayPerson &p, const OverlayStyle &style)
{
  if (!p.has_pose)
    return;
  const Rgb colour = track_colour(p.id);
  for (const auto &[a, b] : skeleton_bones()) {
    const cv::Point2f pa = p.joints2d[size_t(a)], pb = p.joints2d[size_t(b)];
    if (drawable(pa) && drawable(pb))
      canvas.line(pa, pb, colour, style.line_width * 1.5);
  }
  for (const cv::Point2f &j : p.joints2d)
    if (drawable(j))
      canvas.circle(j, style.line_width * 1.5, colour, -1);
}

void draw_flow(Canvas &canvas, const FlowGridView &f, const OverlayStyle &style)
{
  if (f.cols <= 0 || f.rows <= 0 || !f.vectors || !f.valid)
    return;
  if (!(f.step.x > 0) || !(f.step.y > 0))
    throw std::invalid_argument("draw_flow: the flow grid of track " + std::to_string(f.track_id) +
                                " has a non-positive step");
  const double spacing = std::max(8.0, canvas.size().height / 60.0);
  const int every_c = std::max(1, int(std::lround(spacing / f.step.x)));
  const int every_r = std::max(1, int(std::lround(spacing / f.step.y)));
  const Rgb colour = track_colour(f.track_id);
  for (int r = 0; r < f.rows; r += every_r)
    for (int c = 0; c < f.cols; c += every_c) {
      const size_t i = size_t(r) * size_t(f.cols) + size_t(c);
      if (!f.valid[i])
        continue;
      const cv::Point2f v(f.vectors[i].x * f.vector_scale.x, f.vectors[i].y * f.vector_scale.y);
      const cv::Point2f at(f.origin.x + c * f.step.x, f.origin.y + r * f.step.y);
      const cv::Point2f from = at - 4.0f * v;
      if (drawable(from) && drawable(at))
        canvas.arrow(from, at, colour, std::max(1.0, style.line_width * 0.75), 0.3);
    }
}

} // namespace locomotion
