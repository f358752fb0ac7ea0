// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/tsai.hpp"

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace locomotion
{

namespace
{

bool is_space(char c)
{
  return std::isspace(static_cast<unsigned char>(c)) != 0;
}

bool is_name_start(char c)
{
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}

bool is_name_char(char c)
{
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

// The attributes of the first <name .../> element. The core may use no XML library, and
// cv::FileStorage reads only its own <opencv_storage> schema, so this scans by hand: one pass,
// no recursion (std::regex recursed once per character and overflowed the stack on a long
// attribute).
std::map<std::string, std::string>
element_attributes(const std::string &text, const std::string &name, const std::string &source)
{
  // The element: '<', optional space, the name ending at a non-name character, up to '>'.
  std::size_t begin = std::string::npos, end = std::string::npos;
  for (std::size_t lt = text.find('<'); lt != std::string::npos; lt = text.find('<', lt + 1)) {
    std::size_t p = lt + 1;
    while (p < text.size() && is_space(text[p]))
      ++p;
    if (text.compare(p, name.size(), name) != 0)
      continue;
    p += name.size();
    if (p < text.size() && is_name_char(text[p]))
      continue; // <GeometryX>, not <Geometry>
    end = text.find('>', p);
    if (end != std::string::npos)
      begin = p;
    break; // without a '>' after it, no later element has one either
  }
  if (begin == std::string::npos)
    throw std::runtime_error(source + ": Tsai camera XML has no <" + name +
                             "> element; expected <Geometry>, <Intrinsic> and <Extrinsic> "
                             "inside <Camera> as in PETS 2009's View_001.xml");
  // Its attributes: NAME = "VALUE", anything else between them skipped.
  std::map<std::string, std::string> out;
  std::size_t p = begin;
  while (p < end) {
    if (!is_name_start(text[p])) {
      ++p;
      continue;
    }
    const std::size_t key_begin = p;
    while (p < end && is_name_char(text[p]))
      ++p;
    const std::size_t key_end = p;
    // Not an attribute here: resume after the whole name (one starting inside it would fail the
    // same way).
    while (p < end && is_space(text[p]))
      ++p;
    if (p >= end || text[p] != '=')
      continue;
    ++p;
    while (p < end && is_space(text[p]))
      ++p;
    if (p >= end || text[p] != '"')
      continue;
    const std::size_t value_end = text.find('"', p + 1);
    if (value_end == std::string::npos || value_end >= end) {
      p = key_end;
      continue;
    }
    out[text.substr(key_begin, key_end - key_begin)] = text.substr(p + 1, value_end - p - 1);
    p = value_end + 1;
  }
  return out;
}

double attribute_number(const std::map<std::string, std::string> &attributes,
                        const std::string &element, const std::string &key,
                        const std::string &source)
{
  const auto it = attributes.find(key);
  if (it == attributes.end())
    throw std::runtime_error(source + ": <" + element + "> has no attribute \"" + key + "\"; add " +
                             key + "=\"NUMBER\"");
  std::size_t used = 0;
  double value = std::numeric_limits<double>::quiet_NaN();
  try {
    value = std::stod(it->second, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used == 0 || used != it->second.size() || !std::isfinite(value))
    throw std::runtime_error(source + ": <" + element + "> attribute " + key + "=\"" + it->second +
                             "\" is not a finite number");
  return value;
}

// Tsai's distorted → undistorted radius is Ru = Rd (1 + kappa1 Rd²); invert by Newton's method
// (Tsai's own code solves the cubic in closed form; Newton is shorter and as exact here).
std::optional<double> distorted_radius(double kappa1, double ru)
{
  if (kappa1 == 0 || ru == 0)
    return ru;
  double rd = ru;
  for (int i = 0; i < 50; ++i) {
    const double f = rd + kappa1 * rd * rd * rd - ru;
    const double df = 1 + 3 * kappa1 * rd * rd;
    if (df <= 0)
      return std::nullopt; // beyond the fold of a barrel-inverting kappa1 < 0: no valid image
    const double step = f / df;
    rd -= step;
    if (std::abs(step) < 1e-14 * std::max(1.0, std::abs(rd)))
      return rd;
  }
  return std::nullopt;
}

} // namespace

TsaiCamera parse_tsai_xml(const std::string &text, const std::string &source)
{
  const auto geometry = element_attributes(text, "Geometry", source);
  const auto intrinsic = element_attributes(text, "Intrinsic", source);
  const auto extrinsic = element_attributes(text, "Extrinsic", source);
  auto g = [&](const char *key) { return attribute_number(geometry, "Geometry", key, source); };
  auto i = [&](const char *key) { return attribute_number(intrinsic, "Intrinsic", key, source); };
  auto e = [&](const char *key) { return attribute_number(extrinsic, "Extrinsic", key, source); };

  TsaiCamera t;
  const double width = g("width"), height = g("height");
  // At most 1e6 pixels a side, as for the other camera forms (and int stays exact).
  if (width < 1 || height < 1 || width > 1e6 || height > 1e6 || width != std::floor(width) ||
      height != std::floor(height))
    throw std::runtime_error(source +
                             ": <Geometry> width and height must be whole numbers of pixels, "
                             "1 to 1000000");
  t.width = int(width);
  t.height = int(height);
  t.ncx = g("ncx");
  t.nfx = g("nfx");
  t.dx = g("dx");
  t.dy = g("dy");
  t.dpx = g("dpx");
  t.dpy = g("dpy");
  t.focal = i("focal");
  t.kappa1 = i("kappa1");
  t.cx = i("cx");
  t.cy = i("cy");
  t.sx = i("sx");
  t.tx = e("tx");
  t.ty = e("ty");
  t.tz = e("tz");
  t.rx = e("rx");
  t.ry = e("ry");
  t.rz = e("rz");
  if (t.dpx <= 0 || t.dpy <= 0 || t.focal <= 0 || t.sx <= 0)
    throw std::runtime_error(source + ": Tsai dpx, dpy, focal and sx must be positive");
  if (!(t.cx >= 0 && t.cx <= t.width - 1 && t.cy >= 0 && t.cy <= t.height - 1))
    throw std::runtime_error(source + ": <Intrinsic> principal point cx, cy must lie in the " +
                             std::to_string(t.width) + "x" + std::to_string(t.height) + " image");
  return t;
}

TsaiCamera read_tsai_xml(const std::string &path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path + ": cannot open Tsai camera XML");
  std::stringstream text;
  text << in.rdbuf();
  return parse_tsai_xml(text.str(), path);
}

Eigen::Matrix3d tsai_rotation(const TsaiCamera &tsai)
{
  return (Eigen::AngleAxisd(tsai.rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(tsai.ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(tsai.rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

cv::Point2d tsai_project(const TsaiCamera &tsai, const Eigen::Vector3d &world_mm)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d c =
      tsai_rotation(tsai) * world_mm + Eigen::Vector3d(tsai.tx, tsai.ty, tsai.tz);
  if (c.z() <= 0)
    return {nan, nan};
  const double xu = tsai.focal * c.x() / c.z();
  const double yu = tsai.focal * c.y() / c.z();
  const double ru = std::hypot(xu, yu);
  const auto rd = distorted_radius(tsai.kappa1, ru);
  if (!rd)
    return {nan, nan};
  const double scale = ru > 0 ? *rd / ru : 1.0;
  const double xd = xu * scale, yd = yu * scale;
  return {xd * tsai.sx / tsai.dpx + tsai.cx, yd / tsai.dpy + tsai.cy};
}

std::optional<Eigen::Vector3d> tsai_backproject(const TsaiCamera &tsai, cv::Point2d pixel,
                                                double z_mm)
{
  const double xd = tsai.dpx * (pixel.x - tsai.cx) / tsai.sx;
  const double yd = tsai.dpy * (pixel.y - tsai.cy);
  const double k = 1 + tsai.kappa1 * (xd * xd + yd * yd);
  const Eigen::Matrix3d r = tsai_rotation(tsai);
  const Eigen::Vector3d t(tsai.tx, tsai.ty, tsai.tz);
  const Eigen::Vector3d centre = -r.transpose() * t;
  const Eigen::Vector3d ray = r.transpose() * Eigen::Vector3d(xd * k, yd * k, tsai.focal);
  if (std::abs(ray.z()) < 1e-12)
    return std::nullopt;
  const double s = (z_mm - centre.z()) / ray.z();
  if (s <= 0)
    return std::nullopt;
  return Eigen::Vector3d(centre + s * ray);
}

TsaiFit fit_tsai_camera(const TsaiCamera &tsai)
{
  // Points on the ground seen on a pixel grid, lifted to 0, 1 and 2 m: the heights where people's
  // feet and heads are, so the fit is best where the tracker works.
  // 16 px apart up to 768 px sides (PETS 2009's), at most 48 a side beyond: the fit's cost stays
  // bounded for any image size.
  if (tsai.width < 1 || tsai.height < 1)
    throw std::invalid_argument("fit_tsai_camera: the image size must be positive");
  const double grid_step_px = std::max(16.0, std::max(tsai.width, tsai.height) / 48.0);
  constexpr double kMaxRangeMm = 100000.0; // ignore ground beyond 100 m: near the horizon
  const Eigen::Matrix3d r = tsai_rotation(tsai);
  const Eigen::Vector3d centre = -r.transpose() * Eigen::Vector3d(tsai.tx, tsai.ty, tsai.tz);
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  std::vector<Eigen::Vector3d> world_m;
  std::vector<cv::Point2d> tsai_px;
  for (double v = 0; v <= tsai.height - 1; v += grid_step_px)
    for (double u = 0; u <= tsai.width - 1; u += grid_step_px) {
      const auto ground = tsai_backproject(tsai, {u, v}, 0.0);
      if (!ground || (*ground - centre).head<2>().norm() > kMaxRangeMm)
        continue;
      for (double lift_mm : {0.0, 1000.0, 2000.0}) {
        const Eigen::Vector3d p = *ground + Eigen::Vector3d(0, 0, lift_mm);
        const cv::Point2d px = tsai_project(tsai, p);
        if (!(px.x >= 0 && px.y >= 0 && px.x <= tsai.width - 1 && px.y <= tsai.height - 1))
          continue;
        const Eigen::Vector3d m = p / 1000.0;
        world_m.push_back(m);
        tsai_px.push_back(px);
        object.emplace_back(float(m.x()), float(m.y()), float(m.z()));
        image.emplace_back(float(px.x), float(px.y));
      }
    }
  if (object.size() < 20)
    throw std::runtime_error("Tsai camera sees too little ground (" +
                             std::to_string(object.size()) +
                             " grid points) to fit an OpenCV camera; check its extrinsics");

  // Tsai's parameters as the initial guess: focal lengths in pixels, and OpenCV's k1, k2 from the
  // series inverse of Xu = Xd (1 + kappa1 rd²) in normalised coordinates.
  const double fx = tsai.focal * tsai.sx / tsai.dpx, fy = tsai.focal / tsai.dpy;
  const double kappa_n = tsai.kappa1 * tsai.focal * tsai.focal;
  cv::Mat k = (cv::Mat_<double>(3, 3) << fx, 0, tsai.cx, 0, fy, tsai.cy, 0, 0, 1);
  cv::Mat d = (cv::Mat_<double>(1, 5) << -kappa_n, 3 * kappa_n * kappa_n, 0, 0, 0);
  std::vector<cv::Mat> rvecs, tvecs;
  const int flags = cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
  try {
    cv::calibrateCamera(
        std::vector<std::vector<cv::Point3f>>{object}, std::vector<std::vector<cv::Point2f>>{image},
        cv::Size(tsai.width, tsai.height), k, d, rvecs, tvecs, flags,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  } catch (const cv::Exception &e) { // e.g. a principal point outside the image
    throw std::runtime_error("Tsai camera cannot be fitted by an OpenCV camera: " + e.msg);
  }

  const cv::Matx33d camera_matrix(k);
  std::vector<double> distortion(d.begin<double>(), d.end<double>());
  TsaiFit fit{Camera({tsai.width, tsai.height}, camera_matrix, distortion, cv::Vec3d(rvecs[0]),
                     cv::Vec3d(tvecs[0])),
              0, 0, int(world_m.size())};
  std::vector<cv::Point2d> opencv_px;
  fit.camera.project(world_m, opencv_px);
  double sum_sq = 0;
  for (std::size_t n = 0; n < world_m.size(); ++n) {
    double e = cv::norm(opencv_px[n] - tsai_px[n]);
    if (!std::isfinite(e)) // a fitted camera that cannot see a fitting point is a failed fit
      e = std::numeric_limits<double>::infinity();
    sum_sq += e * e;
    fit.max_px = std::max(fit.max_px, e);
  }
  fit.rms_px = std::sqrt(sum_sq / double(world_m.size()));
  return fit;
}

} // namespace locomotion
