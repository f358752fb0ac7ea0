// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_background.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace locomotion
{

namespace
{

// Integer hash to [0, 1) (a splitmix64 finaliser): reproducible texture for any seed and cell,
// with no table to store.
double hash01(std::uint64_t seed, std::int64_t i, std::int64_t j)
{
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + std::uint64_t(i) * 0xBF58476D1CE4E5B9ull +
                    std::uint64_t(j) * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * (1.0 / 9007199254740992.0);
}

// Bilinear value noise in [-1, 1] with cells of `cell` metres.
double value_noise(std::uint64_t seed, double x, double y, double cell)
{
  const double gx = x / cell, gy = y / cell;
  const double fx = std::floor(gx), fy = std::floor(gy);
  const auto i = std::int64_t(fx), j = std::int64_t(fy);
  const double u = gx - fx, v = gy - fy;
  const double a = hash01(seed, i, j), b = hash01(seed, i + 1, j);
  const double c = hash01(seed, i, j + 1), d = hash01(seed, i + 1, j + 1);
  return 2.0 * ((a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v) - 1.0;
}

// Fraction of a pixel of footprint `foot` (m) covered by lines of width w at each multiple of
// period: the box-filtered line pattern, so lines far away fade instead of aliasing.
double line_cover(double x, double period, double w, double foot)
{
  const double f = x / period - std::floor(x / period); // position within the period
  const double d = std::min(f, 1.0 - f) * period;       // distance to the nearest line centre
  const double half = 0.5 * std::max(foot, 1e-6);
  const double overlap = std::clamp(0.5 * w + half - d, 0.0, std::min(w, 2 * half));
  return overlap / (2 * half);
}

} // namespace

cv::Mat3f procedural_background(const Camera &cam, double tile_m, std::uint64_t seed)
{
  const cv::Size size = cam.image_size();
  cv::Mat3f out(size);
  // Ground points at pixel corners, so each pixel's footprint on the ground is known.
  std::vector<std::optional<Eigen::Vector3d>> corners(size_t((size.width + 1) * (size.height + 1)));
  for (int y = 0; y <= size.height; ++y)
    for (int x = 0; x <= size.width; ++x)
      corners[size_t(y * (size.width + 1) + x)] = cam.ground_point({x - 0.5, y - 0.5});
  auto corner = [&](int x, int y) -> const std::optional<Eigen::Vector3d> & {
    return corners[size_t(y * (size.width + 1) + x)];
  };
  const double grout = 0.03 * tile_m;
  const cv::Vec3f paving(150, 146, 136), grout_colour(95, 92, 88), band(110, 100, 92);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const auto &c00 = corner(x, y), &c11 = corner(x + 1, y + 1);
      const auto &c10 = corner(x + 1, y), &c01 = corner(x, y + 1);
      if (!c00 || !c11 || !c10 || !c01) {
        // Sky fading to haze at the horizon, with a skyline of buildings of random heights.
        const double hz = cam.horizon().side({double(x), double(y)}); // < 0 above the horizon
        const double above = std::max(0.0, -hz);
        const int block = int(std::floor(x / 37.0));
        const double building = (8 + 40 * hash01(seed + 5, block, 0)) * size.height / 480.0;
        if (above < building && hash01(seed + 6, block, 0) < 0.7) {
          const double shade = 0.75 + 0.25 * hash01(seed + 7, block, 0);
          const bool window = (int(above / 6) % 2 == 1) && (x % 9 < 4);
          out(y, x) = cv::Vec3f(120, 118, 125) * float(shade * (window ? 0.7 : 1.0));
        } else {
          const double k = std::min(1.0, above / (0.6 * size.height));
          out(y, x) = cv::Vec3f(float(200 - 90 * k), float(215 - 60 * k), 235);
        }
        continue;
      }
      const Eigen::Vector3d g = 0.25 * (*c00 + *c11 + *c10 + *c01);
      const double foot = std::sqrt(std::max(1e-12, ((*c10 - *c00).cross(*c01 - *c00)).norm()));
      const double ti = std::floor(g.x() / tile_m), tj = std::floor(g.y() / tile_m);
      // Per-tile shade, then two octaves of noise; the fine one fades once below a pixel.
      double shade = 0.88 + 0.24 * hash01(seed, std::int64_t(ti), std::int64_t(tj));
      shade += 0.06 * value_noise(seed + 1, g.x(), g.y(), 0.4 * tile_m);
      const double fine_cell = 0.07 * tile_m;
      shade += 0.08 * value_noise(seed + 2, g.x(), g.y(), fine_cell) *
               std::clamp(2.0 - foot / fine_cell, 0.0, 1.0);
      cv::Vec3f col = paving * float(shade);
      const double lx = line_cover(g.x(), tile_m, grout, foot);
      const double ly = line_cover(g.y(), tile_m, grout, foot);
      const double grout_w = 1.0 - (1.0 - lx) * (1.0 - ly);
      col = col * float(1.0 - grout_w) + grout_colour * float(grout_w);
      const double bx = line_cover(g.x(), 8 * tile_m, 0.25 * tile_m, foot);
      col = col * float(1.0 - bx) + band * float(bx);
      out(y, x) = col;
    }
  return out;
}

cv::Mat3f scene_background(const Scene &scene)
{
  const cv::Size size = scene.camera.image_size();
  if (scene.background.image_path.empty())
    return procedural_background(scene.camera, scene.background.tile_m, scene.seed);
  cv::Mat bgr = cv::imread(scene.background.image_path, cv::IMREAD_COLOR);
  if (bgr.empty())
    throw std::runtime_error(scene.source + ": background.image: cannot read " +
                             scene.background.image_path + " as an image (PNG, JPEG, ...)");
  cv::Mat rgb, sized;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::resize(rgb, sized, size, 0, 0, cv::INTER_AREA);
  cv::Mat3f out;
  sized.convertTo(out, CV_32FC3);
  return out;
}

} // namespace locomotion
