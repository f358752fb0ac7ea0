// SPDX-License-Identifier: LGPL-2.1-or-later
// Calibrated pinhole camera with OpenCV lens distortion, looking at the ground plane Z = 0.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace locomotion
{

// The simple camera-file form: a level-mounted camera described by height, tilt, roll and pan.
//
// The camera stands at world (0, 0, camera_height_m). With pan = tilt = roll = 0 it looks along
// world +Y, the image x axis is world +X and the image y axis (down) is world -Z. Then, in order:
// - tilt_deg pitches the optical axis down from horizontal (90 looks straight down);
// - pan_deg turns the camera about world +Z, counter-clockwise seen from above (pan = 90 looks
//   along world -X);
// - roll_deg turns the camera about its own optical axis, clockwise as seen from behind the
//   camera, so the scene appears turned counter-clockwise in the image.
// The principal point is the image centre ((width - 1) / 2, (height - 1) / 2); no distortion.
struct SimpleCameraSpec {
  int image_width = 640;
  int image_height = 480;
  double focal_length_px = 600.0;
  double camera_height_m = 4.0;
  double tilt_deg = 25.0;
  double roll_deg = 0.0;
  double pan_deg = 0.0;
};

// A line a x + b y + c = 0 in undistorted pixel coordinates, with a² + b² = 1 and the ground side
// where a x + b y + c > 0.
struct ImageLine {
  double a = 0, b = 0, c = 0;
  // Signed distance in pixels of an undistorted pixel from the line (positive on the ground side).
  double side(cv::Point2d p) const { return a * p.x + b * p.y + c; }
};

// A calibrated camera: intrinsics, distortion and world→camera pose (rvec, tvec as cv::solvePnP
// returns, world in metres with Z up). Immutable after construction.
class Camera
{
public:
  // Validates and precomputes; throws std::invalid_argument naming what is wrong (singular or
  // malformed camera matrix, distortion vector of a size OpenCV does not use, camera at or below
  // the ground, no ground visible anywhere in the image).
  Camera(cv::Size image_size, const cv::Matx33d &camera_matrix,
         const std::vector<double> &distortion, const cv::Vec3d &rvec, const cv::Vec3d &tvec);

  // Reads a camera file: OpenCV FileStorage YAML/JSON in the full or the simple form, or a Tsai
  // calibration XML (PETS 2009 style, converted by fit_tsai_camera). Throws std::runtime_error
  // naming the file and the missing or malformed key. Defined in camera_file.cpp, the one place
  // that tells the formats apart (load_camera_file).
  static Camera load(const std::string &path);
  // Parses the text of an OpenCV FileStorage camera file (YAML or JSON, full or simple form; XML
  // is refused: OpenCV's XML reader crashes on malformed files); `source` names it in the
  // std::runtime_error thrown for a missing or malformed key.
  static Camera parse_file_storage(const std::string &text, const std::string &source);
  // Writes the full form, YAML or JSON by the extension (.yml, .yaml or .json; others throw
  // std::runtime_error); the optional comment is written first as YAML comment lines (ignored for
  // JSON).
  void save(const std::string &path, const std::string &comment = "") const;
  // Builds the camera that the simple form describes (see SimpleCameraSpec).
  static Camera from_simple(const SimpleCameraSpec &spec);
  // The same camera for frames resized to `size` (e.g. a calibrated 768×576 view decoded or
  // scaled to 384×288): intrinsics scaled, distortion and pose kept. Throws
  // std::invalid_argument when the aspect ratio differs by more than 1 % (a crop, not a resize).
  Camera resized(cv::Size size) const;

  // Pixel of a world point (metres). Points at or behind the camera plane give NaN coordinates.
  cv::Point2d project(const Eigen::Vector3d &world) const;
  // Pixels of many world points; `pixels` is resized to match and reused without reallocation.
  void project(const std::vector<Eigen::Vector3d> &world, std::vector<cv::Point2d> &pixels) const;
  // Ground point (Z = 0) seen at a pixel, undistorting first; nullopt at or above the horizon or
  // where the distortion model cannot be inverted (far outside the calibrated field).
  std::optional<Eigen::Vector3d> ground_point(cv::Point2d pixel) const;
  // World point at height z (metres, below the camera) seen at a pixel: e.g. where a person of
  // known height stands, from the top of their head. nullopt where the ray does not reach it.
  std::optional<Eigen::Vector3d> plane_point(cv::Point2d pixel, double z) const;
  // Height in metres of a vertical person whose feet are at foot_px and the top of the head at
  // head_px. Throws std::invalid_argument if the foot pixel is not on the ground.
  double height_from(cv::Point2d foot_px, cv::Point2d head_px) const;
  // Image length in pixels of a vertical segment of height_m standing on a world point.
  double pixel_height(const Eigen::Vector3d &foot, double height_m) const;
  // Undistorted pixel of a distorted one (nullopt where the distortion cannot be inverted).
  std::optional<cv::Point2d> undistort(cv::Point2d pixel) const;
  // True if the pixel sees the ground in front of the camera.
  bool sees_ground(cv::Point2d pixel) const { return ground_point(pixel).has_value(); }

  // The horizon (vanishing line of the ground plane) in undistorted pixel coordinates.
  const ImageLine &horizon() const { return horizon_; }
  // Camera centre in the world (metres).
  const Eigen::Vector3d &centre() const { return centre_; }
  cv::Size image_size() const { return image_size_; }
  const cv::Matx33d &camera_matrix() const { return camera_matrix_; }
  const std::vector<double> &distortion() const { return distortion_; }
  const cv::Vec3d &rvec() const { return rvec_; }
  const cv::Vec3d &tvec() const { return tvec_; }
  // World→camera rotation.
  const Eigen::Matrix3d &rotation() const { return rotation_; }

private:
  // Normalised (z = 1) camera coordinates → distorted pixel, the OpenCV model.
  cv::Point2d distort_normalised(double x, double y) const;

  cv::Size image_size_;
  cv::Matx33d camera_matrix_;
  std::vector<double> distortion_;
  cv::Vec3d rvec_, tvec_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d translation_;
  Eigen::Vector3d centre_;
  ImageLine horizon_;
  // All 14 OpenCV coefficients, zero-padded, so projection needs no branching on the size.
  double k_[14] = {};
  bool tilted_sensor_ = false;
};

} // namespace locomotion
