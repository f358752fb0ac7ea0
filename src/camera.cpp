// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/camera.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace locomotion
{

namespace
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegree = M_PI / 180.0;
// A pixel whose undistorted point re-distorts further than this is outside the region where the
// distortion model is invertible.
constexpr double kUndistortTolerancePx = 1e-3;
// The most values a camera file's matrix may hold (14 distortion coefficients, with room).
constexpr int kMaxMatrixValues = 16;

bool finite_all(const double *v, std::size_t n)
{
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      return false;
  return true;
}

std::string describe_size(const cv::Mat &m)
{
  return std::to_string(m.rows) + "x" + std::to_string(m.cols);
}

const char *kFormsHelp =
    "a camera file needs either the full form (image_width, image_height, camera_matrix, "
    "distortion_coefficients, rvec, tvec) or the simple form (image_width, image_height, "
    "focal_length_px, camera_height_m, tilt_deg, optional roll_deg, pan_deg)";

cv::FileNode required(const cv::FileStorage &fs, const std::string &key, const std::string &path)
{
  cv::FileNode node = fs[key];
  if (node.empty() || node.isNone())
    throw std::runtime_error(path + ": missing key \"" + key + "\"; " + kFormsHelp);
  return node;
}

double read_number(const cv::FileNode &node, const std::string &key, const std::string &path)
{
  if (!node.isReal() && !node.isInt())
    throw std::runtime_error(path + ": key \"" + key + "\" must be a number");
  const double v = node.real();
  if (!std::isfinite(v))
    throw std::runtime_error(path + ": key \"" + key + "\" must be finite");
  return v;
}

int read_positive_int(const cv::FileStorage &fs, const std::string &key, const std::string &path)
{
  const cv::FileNode node = required(fs, key, path);
  const double v = read_number(node, key, path);
  if (v < 1 || v != std::floor(v) || v > 1e6)
    throw std::runtime_error(path + ": key \"" + key +
                             "\" must be a positive whole number of "
                             "pixels");
  return int(v);
}

// A matrix as cv::FileStorage writes it (!!opencv-matrix) or as a plain sequence of numbers or of
// rows, so hand-written JSON such as [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] also reads.
cv::Mat read_matrix(const cv::FileNode &node, const std::string &key, const std::string &path)
{
  cv::Mat m;
  if (node.isMap()) {
    // OpenCV allocates rows x cols before reading the data: a hostile "rows: 100000" would ask for
    // gigabytes. No camera key holds more than 14 values.
    const cv::FileNode rows = node["rows"], cols = node["cols"];
    if (!rows.isInt() || !cols.isInt())
      throw std::runtime_error(path + ": key \"" + key +
                               "\" is a map but not an opencv-matrix (integer rows and cols, dt, "
                               "data)");
    if ((int(rows) < 0 || int(cols) < 0 || int(rows) > kMaxMatrixValues ||
         int(cols) > kMaxMatrixValues || int(rows) * int(cols) > kMaxMatrixValues))
      throw std::runtime_error(path + ": key \"" + key + "\" is a " + std::to_string(int(rows)) +
                               "x" + std::to_string(int(cols)) +
                               " matrix; a camera key holds at most " +
                               std::to_string(kMaxMatrixValues) + " values");
    try {
      node >> m;
    } catch (const cv::Exception &e) {
      throw std::runtime_error(path + ": key \"" + key + "\" is not a readable matrix: " + e.msg);
    }
    if (m.empty())
      return cv::Mat(0, 1, CV_64F);
    if (m.channels() != 1)
      throw std::runtime_error(path + ": key \"" + key + "\" must be a one-channel matrix");
    m.convertTo(m, CV_64F);
    return m;
  }
  if (!node.isSeq())
    throw std::runtime_error(path + ": key \"" + key +
                             "\" must be a matrix (opencv-matrix or a sequence of numbers)");
  std::vector<std::vector<double>> rows;
  bool nested = false;
  for (const cv::FileNode &item : node) {
    if (item.isSeq()) {
      nested = true;
      std::vector<double> row;
      for (const cv::FileNode &x : item)
        row.push_back(read_number(x, key, path));
      rows.push_back(row);
    } else {
      if (nested)
        throw std::runtime_error(path + ": key \"" + key + "\" mixes numbers and rows");
      if (rows.empty())
        rows.emplace_back();
      rows.front().push_back(read_number(item, key, path));
    }
  }
  if (rows.empty())
    return cv::Mat(0, 1, CV_64F);
  if (!nested) // a flat list reads as a column
    return cv::Mat(rows.front(), true);
  m = cv::Mat(int(rows.size()), int(rows.front().size()), CV_64F);
  for (int r = 0; r < m.rows; ++r) {
    if (int(rows[r].size()) != m.cols)
      throw std::runtime_error(path + ": key \"" + key + "\" has rows of different lengths");
    for (int c = 0; c < m.cols; ++c)
      m.at<double>(r, c) = rows[r][c];
  }
  return m;
}

cv::Vec3d read_vec3(const cv::FileStorage &fs, const std::string &key, const std::string &path)
{
  const cv::Mat m = read_matrix(required(fs, key, path), key, path);
  if (m.total() != 3 || (m.rows != 1 && m.cols != 1))
    throw std::runtime_error(path + ": key \"" + key + "\" must be a 3x1 vector, got " +
                             describe_size(m));
  return {m.at<double>(0), m.at<double>(1), m.at<double>(2)};
}

double optional_number(const cv::FileStorage &fs, const std::string &key, const std::string &path,
                       double fallback)
{
  const cv::FileNode node = fs[key];
  return node.empty() || node.isNone() ? fallback : read_number(node, key, path);
}

// The full or the simple form from an open FileStorage whose top level is a map.
Camera read_forms(const cv::FileStorage &fs, const std::string &path)
{
  const bool full = !fs["camera_matrix"].empty();
  const bool simple = !fs["focal_length_px"].empty();
  if (!full && !simple)
    throw std::runtime_error(path +
                             ": missing key \"camera_matrix\" (full form) or "
                             "\"focal_length_px\" (simple form); " +
                             kFormsHelp);
  if (full && simple)
    throw std::runtime_error(path + ": has both camera_matrix and focal_length_px; keep one form");
  const cv::Size size(read_positive_int(fs, "image_width", path),
                      read_positive_int(fs, "image_height", path));
  try {
    if (simple) {
      SimpleCameraSpec spec;
      spec.image_width = size.width;
      spec.image_height = size.height;
      spec.focal_length_px =
          read_number(required(fs, "focal_length_px", path), "focal_length_px", path);
      spec.camera_height_m =
          read_number(required(fs, "camera_height_m", path), "camera_height_m", path);
      spec.tilt_deg = read_number(required(fs, "tilt_deg", path), "tilt_deg", path);
      spec.roll_deg = optional_number(fs, "roll_deg", path, 0.0);
      spec.pan_deg = optional_number(fs, "pan_deg", path, 0.0);
      return Camera::from_simple(spec);
    }
    const cv::Mat k = read_matrix(fs["camera_matrix"], "camera_matrix", path);
    if (k.rows * k.cols == 9 && (k.rows == 1 || k.cols == 1))
      throw std::runtime_error(path + ": key \"camera_matrix\" must be 3x3, got " +
                               describe_size(k) + " (write it as rows)");
    if (k.rows != 3 || k.cols != 3)
      throw std::runtime_error(path + ": key \"camera_matrix\" must be 3x3, got " +
                               describe_size(k));
    std::vector<double> distortion;
    const cv::FileNode dnode = fs["distortion_coefficients"];
    if (!dnode.empty() && !dnode.isNone()) {
      const cv::Mat d = read_matrix(dnode, "distortion_coefficients", path);
      if (d.total() > 0 && d.rows != 1 && d.cols != 1)
        throw std::runtime_error(path + ": key \"distortion_coefficients\" must be a vector, got " +
                                 describe_size(d));
      for (int i = 0; i < int(d.total()); ++i) // Mat iterators divide by zero on a 0-column Mat
        distortion.push_back(d.at<double>(i));
    }
    return Camera(size, cv::Matx33d(k), distortion, read_vec3(fs, "rvec", path),
                  read_vec3(fs, "tvec", path));
  } catch (const std::invalid_argument &e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

} // namespace

Camera::Camera(cv::Size image_size, const cv::Matx33d &camera_matrix,
               const std::vector<double> &distortion, const cv::Vec3d &rvec, const cv::Vec3d &tvec)
    : image_size_(image_size), camera_matrix_(camera_matrix), distortion_(distortion), rvec_(rvec),
      tvec_(tvec)
{
  if (image_size.width < 1 || image_size.height < 1)
    throw std::invalid_argument("camera image size must be positive, got " +
                                std::to_string(image_size.width) + "x" +
                                std::to_string(image_size.height));
  const cv::Matx33d &k = camera_matrix_;
  if (!finite_all(k.val, 9))
    throw std::invalid_argument("camera_matrix has a non-finite entry");
  if (!(k(0, 0) > 0) || !(k(1, 1) > 0))
    throw std::invalid_argument("camera_matrix is singular or flipped: fx and fy must be > 0");
  if (k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1)
    throw std::invalid_argument("camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1]");
  if (k(0, 1) != 0) // cv::projectPoints ignores skew, so a skewed matrix would be silently wrong
    throw std::invalid_argument("camera_matrix skew (row 0, column 1) must be 0");
  const std::size_t n = distortion_.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
    throw std::invalid_argument("distortion_coefficients must have 0, 4, 5, 8, 12 or 14 entries "
                                "(OpenCV's models), got " +
                                std::to_string(n));
  if (!finite_all(distortion_.data(), n) || !finite_all(rvec.val, 3) || !finite_all(tvec.val, 3))
    throw std::invalid_argument("distortion_coefficients, rvec and tvec must be finite");
  std::copy(distortion_.begin(), distortion_.end(), k_);
  tilted_sensor_ = k_[12] != 0 || k_[13] != 0;

  cv::Matx33d r;
  cv::Rodrigues(rvec_, r);
  cv::cv2eigen(r, rotation_);
  translation_ = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
  centre_ = -rotation_.transpose() * translation_;
  if (!(centre_.z() > 0))
    throw std::invalid_argument("camera centre is at Z = " + std::to_string(centre_.z()) +
                                " m, not above the ground plane Z = 0; check rvec/tvec "
                                "(world→camera, Z up)");

  // Pixels whose ray goes down satisfy l·p > 0 for l = -K^-T (R e_z) (see ground_point).
  const Eigen::Vector3d up_cam = rotation_.col(2);
  Eigen::Matrix3d ke;
  cv::cv2eigen(k, ke);
  Eigen::Vector3d l = -ke.inverse().transpose() * up_cam;
  const double norm_ab = std::hypot(l.x(), l.y());
  if (norm_ab > 1e-12)
    l /= norm_ab;
  else // looking straight down (or up): the horizon is at infinity
    l = Eigen::Vector3d(0, 0, l.z() > 0 ? 1.0 : -1.0);
  horizon_ = {l.x(), l.y(), l.z()};

  const double w = image_size.width - 1, h = image_size.height - 1;
  bool sees_any_ground = false;
  for (cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(w, 0), cv::Point2d(0, h), cv::Point2d(w, h),
                        cv::Point2d(w / 2, h / 2), cv::Point2d(w / 2, h)})
    sees_any_ground = sees_any_ground || ground_point(p).has_value();
  if (!sees_any_ground)
    throw std::invalid_argument("camera sees no ground: the whole image is above the horizon; "
                                "tilt the camera down or check rvec");
}

cv::Point2d Camera::distort_normalised(double x, double y) const
{
  if (tilted_sensor_) { // the tilted-sensor model is rare: leave it to OpenCV
    std::vector<cv::Point3d> in{{x, y, 1.0}};
    std::vector<cv::Point2d> out;
    cv::projectPoints(in, cv::Vec3d(), cv::Vec3d(), camera_matrix_, distortion_, out);
    return out[0];
  }
  // OpenCV's rational + thin-prism model, written out so that single points cost no allocation
  // (cv::projectPoints wraps every call in Mats); test_camera checks it against cv::projectPoints.
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial =
      (1 + k_[0] * r2 + k_[1] * r4 + k_[4] * r6) / (1 + k_[5] * r2 + k_[6] * r4 + k_[7] * r6);
  const double xd =
      x * radial + 2 * k_[2] * x * y + k_[3] * (r2 + 2 * x * x) + k_[8] * r2 + k_[9] * r4;
  const double yd =
      y * radial + k_[2] * (r2 + 2 * y * y) + 2 * k_[3] * x * y + k_[10] * r2 + k_[11] * r4;
  return {camera_matrix_(0, 0) * xd + camera_matrix_(0, 2),
          camera_matrix_(1, 1) * yd + camera_matrix_(1, 2)};
}

cv::Point2d Camera::project(const Eigen::Vector3d &world) const
{
  const Eigen::Vector3d c = rotation_ * world + translation_;
  if (!(c.z() > 0))
    return {kNaN, kNaN};
  return distort_normalised(c.x() / c.z(), c.y() / c.z());
}

void Camera::project(const std::vector<Eigen::Vector3d> &world,
                     std::vector<cv::Point2d> &pixels) const
{
  pixels.resize(world.size());
  for (std::size_t i = 0; i < world.size(); ++i)
    pixels[i] = project(world[i]);
}

std::optional<cv::Point2d> Camera::undistort(cv::Point2d pixel) const
{
  if (!std::isfinite(pixel.x) || !std::isfinite(pixel.y))
    return std::nullopt;
  const double fx = camera_matrix_(0, 0), fy = camera_matrix_(1, 1);
  const double cx = camera_matrix_(0, 2), cy = camera_matrix_(1, 2);
  double nx = (pixel.x - cx) / fx, ny = (pixel.y - cy) / fy;
  if (!distortion_.empty()) {
    // Mat headers over stack data: cv::undistortPoints then allocates nothing.
    cv::Point2d in = pixel, out;
    cv::Mat src(1, 1, CV_64FC2, &in), dst(1, 1, CV_64FC2, &out);
    cv::undistortPoints(
        src, dst, camera_matrix_, distortion_, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    nx = out.x;
    ny = out.y;
    if (cv::norm(distort_normalised(nx, ny) - pixel) > kUndistortTolerancePx)
      return std::nullopt;
  }
  return cv::Point2d(fx * nx + cx, fy * ny + cy);
}

std::optional<Eigen::Vector3d> Camera::ground_point(cv::Point2d pixel) const
{
  return plane_point(pixel, 0.0);
}

std::optional<Eigen::Vector3d> Camera::plane_point(cv::Point2d pixel, double z) const
{
  if (!(z < centre_.z()))
    return std::nullopt;
  const auto u = undistort(pixel);
  if (!u)
    return std::nullopt;
  const Eigen::Vector3d ray_cam((u->x - camera_matrix_(0, 2)) / camera_matrix_(0, 0),
                                (u->y - camera_matrix_(1, 2)) / camera_matrix_(1, 1), 1.0);
  const Eigen::Vector3d ray = rotation_.transpose() * ray_cam;
  // Within ~1e-9 of horizontal the intersection is beyond any use (and numerically meaningless).
  if (!(ray.z() < -1e-9 * ray.norm()))
    return std::nullopt;
  const double s = (z - centre_.z()) / ray.z();
  Eigen::Vector3d p = centre_ + s * ray;
  p.z() = z; // exactly on the plane, not 1e-16 off
  return p;
}

double Camera::height_from(cv::Point2d foot_px, cv::Point2d head_px) const
{
  const auto foot = ground_point(foot_px);
  if (!foot)
    throw std::invalid_argument("height_from: foot pixel (" + std::to_string(foot_px.x) + ", " +
                                std::to_string(foot_px.y) +
                                ") does not see the ground (at or above the horizon)");
  const auto head = undistort(head_px);
  if (!head)
    throw std::invalid_argument("height_from: head pixel is outside the camera's distortion model");
  const Eigen::Vector3d ray =
      rotation_.transpose() *
      Eigen::Vector3d((head->x - camera_matrix_(0, 2)) / camera_matrix_(0, 0),
                      (head->y - camera_matrix_(1, 2)) / camera_matrix_(1, 1), 1.0);
  // Closest approach of the vertical line foot + h·Z and the head ray centre + s·ray.
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d w0 = *foot - centre_;
  const double b = up.dot(ray), c = ray.dot(ray), d = up.dot(w0), e = ray.dot(w0);
  const double denom = c - b * b; // |up|² = 1
  if (denom < 1e-12 * c)
    throw std::invalid_argument("height_from: the head ray is parallel to the vertical at the "
                                "foot (camera looking straight down on the person)");
  return (b * e - c * d) / denom;
}

double Camera::pixel_height(const Eigen::Vector3d &foot, double height_m) const
{
  return cv::norm(project(foot + Eigen::Vector3d(0, 0, height_m)) - project(foot));
}

Camera Camera::resized(cv::Size size) const
{
  const cv::Size own = image_size();
  if (size == own)
    return *this;
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("camera: cannot resize to an empty image");
  const double sx = double(size.width) / own.width, sy = double(size.height) / own.height;
  if (std::abs(sx / sy - 1.0) > 0.01)
    throw std::invalid_argument(
        "camera: calibrated for " + std::to_string(own.width) + "x" + std::to_string(own.height) +
        " but the frames are " + std::to_string(size.width) + "x" + std::to_string(size.height) +
        ", another aspect ratio: give a camera file calibrated for this view");
  cv::Matx33d k = camera_matrix();
  // Pixel centres: x' + 0.5 = (x + 0.5) * s.
  k(0, 0) *= sx;
  k(0, 1) *= sx;
  k(0, 2) = (k(0, 2) + 0.5) * sx - 0.5;
  k(1, 1) *= sy;
  k(1, 2) = (k(1, 2) + 0.5) * sy - 0.5;
  return Camera(size, k, distortion(), rvec(), tvec());
}

Camera Camera::from_simple(const SimpleCameraSpec &s)
{
  if (s.image_width < 1 || s.image_height < 1)
    throw std::invalid_argument("simple camera: image_width and image_height must be positive");
  if (!(s.focal_length_px > 0) || !std::isfinite(s.focal_length_px))
    throw std::invalid_argument("simple camera: focal_length_px must be a positive number");
  if (!(s.camera_height_m > 0) || !std::isfinite(s.camera_height_m))
    throw std::invalid_argument("simple camera: camera_height_m must be above the ground (> 0)");
  if (!(std::abs(s.tilt_deg) <= 90) || !std::isfinite(s.roll_deg) || !std::isfinite(s.pan_deg))
    throw std::invalid_argument("simple camera: tilt_deg must be within [-90, 90] and roll_deg, "
                                "pan_deg finite");
  // Columns: the camera's x (right), y (down) and z (forward) axes in the world at rest.
  Eigen::Matrix3d rest;
  rest << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const Eigen::Matrix3d camera_to_world =
      (Eigen::AngleAxisd(s.pan_deg * kDegree, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(-s.tilt_deg * kDegree, Eigen::Vector3d::UnitX()))
          .toRotationMatrix() *
      rest * Eigen::AngleAxisd(s.roll_deg * kDegree, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d world_to_camera = camera_to_world.transpose();
  const Eigen::Vector3d t = -world_to_camera * Eigen::Vector3d(0, 0, s.camera_height_m);
  cv::Matx33d r;
  cv::eigen2cv(world_to_camera, r);
  cv::Vec3d rvec;
  cv::Rodrigues(r, rvec);
  const cv::Matx33d k(s.focal_length_px, 0, (s.image_width - 1) / 2.0, 0, s.focal_length_px,
                      (s.image_height - 1) / 2.0, 0, 0, 1);
  return Camera({s.image_width, s.image_height}, k, {}, rvec, cv::Vec3d(t.x(), t.y(), t.z()));
}

Camera Camera::parse_file_storage(const std::string &text, const std::string &path)
{
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw std::runtime_error(path + ": empty camera file; " + kFormsHelp);
  // OpenCV 4.6's FileStorage XML reader dereferences NULL on malformed files (e.g. "<?xml v="),
  // so XML never reaches it: XML camera files are Tsai's, told apart before this.
  const std::size_t bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  if (text.compare(bom, 5, "<?xml") == 0 || text.compare(bom, 1, "<") == 0)
    throw std::runtime_error(path +
                             ": an XML camera file must be Tsai's (PETS 2009 style: <Camera> with "
                             "<Geometry>, <Intrinsic> and <Extrinsic>); give an OpenCV camera as "
                             "YAML or JSON");
  // OpenCV asserts (cv::Exception) on what it cannot read: a message naming the file instead.
  const std::string unreadable = path + ": not a readable OpenCV FileStorage YAML/JSON camera file";
  try {
    cv::FileStorage fs;
    // From memory: the format (YAML, JSON or XML) is told from the text, as for a file.
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened())
      throw std::runtime_error(unreadable);
    if (!fs.root().isMap()) // a list or a scalar at the top, where the keys should be
      throw std::runtime_error(path + ": the top level must be a map of keys; " + kFormsHelp);
    return read_forms(fs, path);
  } catch (const std::runtime_error &) {
    throw; // ours, naming the key
  } catch (const cv::Exception &e) {
    throw std::runtime_error(unreadable + ": " + e.msg);
  } catch (const std::exception &e) { // OpenCV's YAML reader lets std::length_error out (fuzzing)
    throw std::runtime_error(unreadable + ": " + e.what());
  }
}

void Camera::save(const std::string &path, const std::string &comment) const
{
  auto ends_with = [&](const char *ext) {
    const std::size_t n = std::strlen(ext);
    return path.size() >= n && path.compare(path.size() - n, n, ext) == 0;
  };
  // FileStorage writes XML for any other extension, which load() does not read.
  if (!ends_with(".yml") && !ends_with(".yaml") && !ends_with(".json"))
    throw std::runtime_error(path + ": a camera file is written as YAML or JSON: name it .yml, "
                                    ".yaml or .json");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception &e) {
    throw std::runtime_error(path + ": cannot write camera file: " + e.msg);
  }
  if (!fs.isOpened())
    throw std::runtime_error(path + ": cannot write camera file (check the folder exists)");
  const bool json = ends_with(".json");
  if (!comment.empty() && !json) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);)
      fs.writeComment(line);
  }
  fs << "image_width" << image_size_.width;
  fs << "image_height" << image_size_.height;
  fs << "camera_matrix" << cv::Mat(camera_matrix_);
  fs << "distortion_coefficients" << cv::Mat(distortion_, true);
  fs << "rvec" << cv::Mat(rvec_);
  fs << "tvec" << cv::Mat(tvec_);
}

} // namespace locomotion
