// SPDX-License-Identifier: LGPL-2.1-or-later
// Synthetic foreground for the tracker tests: upright people (body and head as flat quads facing
// the camera) and other objects rasterised through a known camera, with their blobs.
#pragma once

#include "locomotion/background.hpp"
#include "locomotion/camera.hpp"

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>

#include <vector>

namespace tracker_scene
{

using locomotion::Blob;
using locomotion::Camera;

// The test camera: 640×480, f = 600 px, 4 m up, tilted 25° down, looking along +Y (image right
// is world +X); the image centre sees the ground 8.6 m away.
inline Camera test_camera()
{
  return Camera::from_simple({640, 480, 600, 4.0, 25});
}

// A mask at frame resolution divided by scale, with helpers to draw world objects on it.
struct Scene {
  const Camera &camera;
  double scale = 1;
  cv::Mat mask;

  Scene(const Camera &c, double s) : camera(c), scale(s)
  {
    const cv::Size f = c.image_size();
    mask = cv::Mat::zeros(static_cast<int>(std::ceil(f.height / s)),
                          static_cast<int>(std::ceil(f.width / s)), CV_8U);
  }

  void clear() { mask.setTo(0); }

  // A vertical rectangle facing the camera (in the X-Z plane at depth y): x0..x1, z0..z1.
  void quad(double x0, double x1, double y, double z0, double z1)
  {
    constexpr int shift = 4; // sub-pixel vertices, so motion is not quantised to whole pixels
    cv::Point pts[4];
    const Eigen::Vector3d corners[4] = {{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}};
    for (int i = 0; i < 4; ++i) {
      const cv::Point2d p = camera.project(corners[i]);
      // Frame pixel centre → mask pixel centre.
      const double mx = (p.x + 0.5) / scale - 0.5, my = (p.y + 0.5) / scale - 0.5;
      pts[i] = cv::Point(static_cast<int>(std::lround(mx * (1 << shift))),
                         static_cast<int>(std::lround(my * (1 << shift))));
    }
    cv::fillConvexPoly(mask, pts, 4, cv::Scalar(255), cv::LINE_8, shift);
  }

  // An upright person standing at (x, y): body 0.45 m wide to the shoulders (82 % of the
  // height), head 0.2 m wide above. gap_z, if > 0, cuts a 0.1 m band out of the body there.
  void person(double x, double y, double height = 1.75, double gap_z = -1)
  {
    const double shoulders = 0.82 * height;
    if (gap_z > 0) {
      quad(x - 0.225, x + 0.225, y, 0, gap_z - 0.05);
      quad(x - 0.225, x + 0.225, y, gap_z + 0.05, shoulders);
    } else {
      quad(x - 0.225, x + 0.225, y, 0, shoulders);
    }
    quad(x - 0.1, x + 0.1, y, shoulders, height);
  }

  // The blobs of the mask, in frame pixels.
  std::vector<Blob> blobs()
  {
    std::vector<Blob> out;
    cv::Mat labels, stats, centroids;
    locomotion::find_blobs(mask, 10, out, labels, stats, centroids);
    for (Blob &b : out) {
      b.box = cv::Rect(static_cast<int>(std::lround(b.box.x * scale)),
                       static_cast<int>(std::lround(b.box.y * scale)),
                       static_cast<int>(std::lround(b.box.width * scale)),
                       static_cast<int>(std::lround(b.box.height * scale)));
      b.area = static_cast<int>(b.area * scale * scale);
      b.centroid = {(b.centroid.x + 0.5) * scale - 0.5, (b.centroid.y + 0.5) * scale - 0.5};
    }
    return out;
  }
};

} // namespace tracker_scene
