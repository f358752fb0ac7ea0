// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/overlay_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace locomotion
{

namespace
{

// Farther than this from the world origin (m) a joint is taken for garbage, not a person.
constexpr float kFarOffM = 1e4f;

bool finite(const cv::Point3f &p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         std::abs(p.x) < kFarOffM && std::abs(p.y) < kFarOffM && std::abs(p.z) < kFarOffM;
}

} // namespace

cv::Point2d ViewProjection::axes(const cv::Point3f &w) const
{
  return view == OverlayView::Top ? cv::Point2d(w.x, w.y) : cv::Point2d(w.x, w.z);
}

cv::Point2f ViewProjection::project(const cv::Point3f &world) const
{
  const cv::Point2d a = axes(world);
  return {float(inset.x + offset.x + (a.x - lo.x) * scale),
          float(inset.y + inset.height - (offset.y + (a.y - lo.y) * scale))};
}

cv::Rect view_inset_rect(cv::Size frame)
{
  const int w = frame.width / 3, h = frame.height / 3;
  return {frame.width - w, 0, w, h};
}

ViewProjection fit_view(OverlayView view, const std::vector<OverlayPerson> &people,
                        const cv::Rect &inset, double margin_m)
{
  if (inset.width <= 0 || inset.height <= 0)
    throw std::invalid_argument("fit_view: the inset must have a positive size, got " +
                                std::to_string(inset.width) + "x" + std::to_string(inset.height));
  if (!(margin_m >= 0))
    throw std::invalid_argument("fit_view: the margin must be non-negative metres");
  ViewProjection p;
  p.view = view;
  p.inset = inset;
  const double inf = std::numeric_limits<double>::infinity();
  cv::Point2d lo(inf, inf), hi(-inf, -inf);
  for (const OverlayPerson &person : people) {
    if (!person.has_pose)
      continue;
    for (const cv::Point3f &j : person.joints3d) {
      if (!finite(j))
        continue;
      const cv::Point2d a = p.axes(j);
      lo = {std::min(lo.x, a.x), std::min(lo.y, a.y)};
      hi = {std::max(hi.x, a.x), std::max(hi.y, a.y)};
    }
  }
  if (!(lo.x <= hi.x)) // nobody with a pose: a 4 m square from the origin
    lo = {0, 0}, hi = {4, view == OverlayView::Side ? 2.0 : 4.0};
  if (view == OverlayView::Side)
    lo.y = std::min(lo.y, 0.0), hi.y = std::max(hi.y, 0.0);
  lo -= cv::Point2d(margin_m, margin_m);
  hi += cv::Point2d(margin_m, margin_m);
  // Whole metres: the grid lines sit on the border and the view moves in steps, not jitters.
  lo = {std::floor(lo.x), std::floor(lo.y)};
  hi = {std::ceil(hi.x), std::ceil(hi.y)};
  for (double *l : {&lo.x, &lo.y}) {
    double *h = l == &lo.x ? &hi.x : &hi.y;
    if (*h - *l < 2.0) {
      const double grow = std::ceil((2.0 - (*h - *l)) / 2.0);
      *l -= grow, *h += grow;
    }
  }
  p.lo = lo;
  p.hi = hi;
  p.scale = std::min(inset.width / (hi.x - lo.x), inset.height / (hi.y - lo.y));
  p.offset = {(inset.width - (hi.x - lo.x) * p.scale) / 2.0,
              (inset.height - (hi.y - lo.y) * p.scale) / 2.0};
  return p;
}

void draw_view(Canvas &canvas, const ViewProjection &p, const std::vector<OverlayPerson> &people,
               const OverlayStyle &style)
{
  // A few pixels are no inset (and would invert the clamps below).
  if (p.view == OverlayView::None || p.inset.width < 16 || p.inset.height < 16)
    return;
  const Rgb background{16, 18, 24}, grid{60, 64, 76}, ground{140, 140, 150};
  canvas.rectangle(cv::Rect2f(p.inset), background, -1);
  // Grid lines every metre over the fitted extent.
  // Grid lines on the extent's edge may fall on the inset's border: keep them a pixel inside.
  auto at = [&](double u, double v) {
    const double x = p.inset.x + p.offset.x + (u - p.lo.x) * p.scale;
    const double y = p.inset.y + p.inset.height - (p.offset.y + (v - p.lo.y) * p.scale);
    return cv::Point2f(float(std::clamp(x, p.inset.x + 1.0, p.inset.br().x - 2.0)),
                       float(std::clamp(y, p.inset.y + 1.0, p.inset.br().y - 2.0)));
  };
  // At most about 20 lines each way: people spread over a wide square get a coarser grid.
  const double step_u = std::max(1.0, std::ceil((p.hi.x - p.lo.x) / 20.0));
  const double step_v = std::max(1.0, std::ceil((p.hi.y - p.lo.y) / 20.0));
  const int lines_u = int((p.hi.x - p.lo.x) / step_u + 1e-9),
            lines_v = int((p.hi.y - p.lo.y) / step_v + 1e-9);
  for (int i = 0; i <= lines_u; ++i) {
    const double u = p.lo.x + i * step_u;
    canvas.line(at(u, p.lo.y), at(u, p.hi.y), grid, 1);
  }
  for (int i = 0; i <= lines_v; ++i) {
    const double v = p.lo.y + i * step_v;
    const bool is_ground = p.view == OverlayView::Side && std::abs(v) < 1e-9;
    canvas.line(at(p.lo.x, v), at(p.hi.x, v), is_ground ? ground : grid, is_ground ? 2 : 1);
  }
  // The border just inside the inset: anti-aliasing must not spill onto the video.
  canvas.rectangle(
      cv::Rect2f(p.inset.x + 1.0f, p.inset.y + 1.0f, p.inset.width - 2.0f, p.inset.height - 2.0f),
      ground, 1);
  const double width = std::max(1.0, style.line_width);
  for (const OverlayPerson &person : people) {
    if (!person.has_pose)
      continue;
    const Rgb colour = track_colour(person.id);
    for (const auto &[a, b] : skeleton_bones()) {
      const cv::Point3f wa = person.joints3d[size_t(a)], wb = person.joints3d[size_t(b)];
      if (finite(wa) && finite(wb))
        canvas.line(p.project(wa), p.project(wb), colour, width);
    }
    const cv::Point3f head = person.joints3d[size_t(Joint::Head)];
    if (finite(head))
      canvas.circle(p.project(head), width * 2, colour, -1);
  }
}

} // namespace locomotion
