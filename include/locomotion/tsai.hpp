// SPDX-License-Identifier: LGPL-2.1-or-later
// Tsai's (1987) camera model as the PETS 2009 calibration XML gives it, and its conversion to an
// OpenCV camera.
#pragma once

#include "locomotion/camera.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <optional>
#include <string>

namespace locomotion
{

// Tsai's camera parameters: lengths in millimetres, angles in radians, world→camera.
struct TsaiCamera {
  int width = 0, height = 0;
  // Sensor elements and frame-grabber pixels along x, element size (mm), effective pixel size (mm).
  double ncx = 0, nfx = 0, dx = 0, dy = 0, dpx = 0, dpy = 0;
  // Focal length (mm), radial distortion (1/mm², distorted → undistorted), principal point (px),
  // horizontal scale uncertainty.
  double focal = 0, kappa1 = 0, cx = 0, cy = 0, sx = 1;
  // World→camera translation (mm) and rotation angles: R = Rz(rz) Ry(ry) Rx(rx).
  double tx = 0, ty = 0, tz = 0, rx = 0, ry = 0, rz = 0;
};

// Reads a Tsai calibration XML; throws std::runtime_error naming the file and the missing or
// malformed element or attribute.
TsaiCamera read_tsai_xml(const std::string &path);
// Same, from the XML text; `source` names it in error messages.
TsaiCamera parse_tsai_xml(const std::string &text, const std::string &source);

// World→camera rotation of Tsai's angles.
Eigen::Matrix3d tsai_rotation(const TsaiCamera &tsai);
// Pixel of a world point in millimetres by Tsai's model (NaN behind the camera).
cv::Point2d tsai_project(const TsaiCamera &tsai, const Eigen::Vector3d &world_mm);
// World point (mm) on the plane Z = z_mm seen at a pixel; nullopt if the ray misses it.
std::optional<Eigen::Vector3d> tsai_backproject(const TsaiCamera &tsai, cv::Point2d pixel,
                                                double z_mm);

// An OpenCV camera fitted to a Tsai camera, with the fit's reprojection error.
struct TsaiFit {
  Camera camera;
  // Over the fitting points: RMS and largest distance in pixels between the two models.
  double rms_px = 0;
  double max_px = 0;
  int points = 0;
};

// Fits an OpenCV camera (fx, fy, cx, cy, k1, k2, rvec, tvec; world in metres) to points on the
// ground and 1 m and 2 m above it, spread over the image and projected by Tsai's model. Throws
// std::runtime_error when the camera sees too little ground or OpenCV cannot fit it, and
// std::invalid_argument when the fitted camera is not a valid one.
TsaiFit fit_tsai_camera(const TsaiCamera &tsai);

} // namespace locomotion
