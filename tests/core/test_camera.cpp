// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/camera.hpp"
#include "locomotion/camera_file.hpp"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>

using namespace locomotion;

namespace
{

constexpr double kDeg = M_PI / 180.0;

std::string temp_path(const std::string &name)
{
  return (std::filesystem::temp_directory_path() /
          ("locomotion-test-camera-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

void write_text(const std::string &path, const std::string &text)
{
  std::ofstream(path) << text;
}

// The message of the std::runtime_error that loading `text` as a camera file throws.
std::string load_error(const std::string &name, const std::string &text)
{
  const std::string path = temp_path(name);
  write_text(path, text);
  try {
    Camera::load(path);
  } catch (const std::runtime_error &e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "no error";
}

// A camera 5 m up with strong barrel distortion and some tangential terms.
Camera distorted_camera(std::vector<double> distortion = {-0.25, 0.08, 0.001, -0.0015, -0.01})
{
  SimpleCameraSpec spec{800, 600, 700, 5.0, 35, 3, -20};
  const Camera pinhole = Camera::from_simple(spec);
  return Camera(pinhole.image_size(), pinhole.camera_matrix(), distortion, pinhole.rvec(),
                pinhole.tvec());
}

std::string source_dir()
{
  const char *dir = std::getenv("LOCOMOTION_SOURCE_DIR");
  return dir ? dir : "";
}

} // namespace

TEST(Camera, SimpleFormStandsAtItsHeightAndLooksAlongY)
{
  const double h = 4.0, tilt = 25.0;
  const Camera camera = Camera::from_simple({640, 480, 600, h, tilt, 0, 0});
  EXPECT_NEAR((camera.centre() - Eigen::Vector3d(0, 0, h)).norm(), 0, 1e-12);
  // The principal point sees the ground h / tan(tilt) ahead along +Y.
  const auto ahead = camera.ground_point({319.5, 239.5});
  ASSERT_TRUE(ahead);
  EXPECT_NEAR((*ahead - Eigen::Vector3d(0, h / std::tan(tilt * kDeg), 0)).norm(), 0, 1e-9);
  // World +X is image right.
  EXPECT_GT(camera.project({1, 5, 0}).x, 319.5);
}

TEST(Camera, PanTurnsCounterClockwiseSeenFromAbove)
{
  const double h = 3.0, tilt = 30.0;
  const Camera camera = Camera::from_simple({640, 480, 500, h, tilt, 0, 90});
  const auto ahead = camera.ground_point({319.5, 239.5});
  ASSERT_TRUE(ahead);
  EXPECT_NEAR((*ahead - Eigen::Vector3d(-h / std::tan(tilt * kDeg), 0, 0)).norm(), 0, 1e-9);
}

TEST(Camera, RollTurnsTheSceneCounterClockwiseInTheImage)
{
  const Camera camera = Camera::from_simple({640, 480, 500, 3.0, 0, 10, 0});
  // A point level with the camera, 10 m ahead and 1 m to the right, rises in the image by
  // roll (the image y axis points down).
  const cv::Point2d p = camera.project({1, 10, 3});
  const double angle = std::atan2(-(p.y - 239.5), p.x - 319.5);
  EXPECT_NEAR(angle, 10 * kDeg, 1e-9);
}

TEST(Camera, LevelCameraImagesHeightsAsFocalTimesHeightOverDistance)
{
  const double f = 550, h = 1.6;
  const Camera camera = Camera::from_simple({640, 480, f, 2.5, 0, 0, 0});
  for (double distance : {3.0, 7.0, 20.0}) {
    const Eigen::Vector3d foot(0.7, distance, 0);
    EXPECT_NEAR(camera.pixel_height(foot, h), f * h / distance, 1e-9);
  }
  // Its horizon is the image row through the principal point, the ground below it.
  EXPECT_NEAR(std::abs(camera.horizon().b), 1, 1e-12);
  EXPECT_NEAR(camera.horizon().side({100, 239.5}), 0, 1e-9);
  EXPECT_GT(camera.horizon().side({100, 400}), 0);
}

TEST(Camera, HorizonOfATiltedCameraIsFocalTimesTanTiltAboveCentre)
{
  const double f = 600, tilt = 12;
  const Camera camera = Camera::from_simple({640, 480, f, 4, tilt, 0, 0});
  const double horizon_y = 239.5 - f * std::tan(tilt * kDeg);
  EXPECT_NEAR(camera.horizon().side({10, horizon_y}), 0, 1e-9);
  EXPECT_FALSE(camera.ground_point({320, horizon_y - 1}));
  EXPECT_FALSE(camera.ground_point({320, horizon_y}));
  EXPECT_TRUE(camera.ground_point({320, horizon_y + 1}));
  EXPECT_THROW(camera.height_from({320, horizon_y - 5}, {320, horizon_y - 50}),
               std::invalid_argument);
}

TEST(Camera, ProjectionMatchesOpenCv)
{
  const std::vector<std::vector<double>> models = {
      {},
      {-0.2, 0.05, 0.001, 0.002},
      {-0.25, 0.08, 0.001, -0.0015, -0.01},
      {-0.2, 0.05, 0.001, 0.002, 0.01, 0.1, 0.02, 0.003},
      {-0.2, 0.05, 0.001, 0.002, 0.01, 0.1, 0.02, 0.003, 0.001, -0.002, 0.0005, 0.001},
      {-0.2, 0.05, 0.001, 0.002, 0.01, 0.1, 0.02, 0.003, 0.001, -0.002, 0.0005, 0.001, 0.01,
       -0.02}};
  std::vector<Eigen::Vector3d> world;
  for (double x = -6; x <= 6; x += 1.5)
    for (double y = 4; y <= 20; y += 2)
      for (double z : {0.0, 0.9, 1.8})
        world.emplace_back(x, y, z);
  for (const auto &model : models) {
    const Camera camera = distorted_camera(model);
    std::vector<cv::Point3d> cv_world;
    for (const auto &p : world)
      cv_world.emplace_back(p.x(), p.y(), p.z());
    std::vector<cv::Point2d> expected, ours;
    cv::projectPoints(cv_world, camera.rvec(), camera.tvec(), camera.camera_matrix(),
                      camera.distortion(), expected);
    camera.project(world, ours);
    ASSERT_EQ(ours.size(), world.size());
    for (std::size_t i = 0; i < world.size(); ++i) {
      EXPECT_NEAR(ours[i].x, expected[i].x, 1e-7) << model.size() << " coefficients";
      EXPECT_NEAR(ours[i].y, expected[i].y, 1e-7) << model.size() << " coefficients";
      EXPECT_EQ(ours[i], camera.project(world[i]));
    }
  }
}

TEST(Camera, PointsBehindTheCameraProjectToNaN)
{
  const Camera camera = Camera::from_simple({});
  const cv::Point2d p = camera.project({0, -5, 0});
  EXPECT_TRUE(std::isnan(p.x) && std::isnan(p.y));
}

TEST(Camera, WorldImageGroundRoundTripWithinOneMillimetre)
{
  for (const Camera &camera : {Camera::from_simple({}), distorted_camera()}) {
    int checked = 0;
    double worst = 0;
    for (int v = 0; v < camera.image_size().height; v += 20)
      for (int u = 0; u < camera.image_size().width; u += 20) {
        const auto ground = camera.ground_point({double(u), double(v)});
        if (!ground)
          continue;
        // Back from the ground point to the image, and to the ground again.
        const cv::Point2d pixel = camera.project(*ground);
        EXPECT_NEAR(pixel.x, u, 1e-6);
        EXPECT_NEAR(pixel.y, v, 1e-6);
        const auto again = camera.ground_point(pixel);
        ASSERT_TRUE(again);
        worst = std::max(worst, (*again - *ground).norm());
        ++checked;
      }
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(checked, 500);
  }
}

TEST(Camera, HeightFromFootAndHeadPixels)
{
  const Camera camera = distorted_camera();
  for (const Eigen::Vector3d &foot :
       {Eigen::Vector3d(-1.0, 6.0, 0), Eigen::Vector3d(2.0, 10.0, 0), Eigen::Vector3d(0, 15, 0)})
    for (double h : {0.9, 1.75}) {
      const cv::Point2d foot_px = camera.project(foot);
      const cv::Point2d head_px = camera.project(foot + Eigen::Vector3d(0, 0, h));
      EXPECT_NEAR(camera.height_from(foot_px, head_px), h, 1e-6);
      EXPECT_NEAR(camera.pixel_height(foot, h), cv::norm(head_px - foot_px), 1e-9);
    }
}

TEST(Camera, SimpleAndFullFormOfTheSameCameraAgree)
{
  const std::string simple_yml = temp_path("simple.yml"), simple_json = temp_path("simple.json");
  {
    cv::FileStorage yml(simple_yml, cv::FileStorage::WRITE);
    cv::FileStorage json(simple_json, cv::FileStorage::WRITE);
    for (cv::FileStorage *fs : {&yml, &json}) {
      *fs << "image_width" << 768 << "image_height" << 576 << "focal_length_px" << 800.0;
      *fs << "camera_height_m" << 6.0 << "tilt_deg" << 30.0 << "roll_deg" << 2.0 << "pan_deg"
          << -15.0;
    }
  }
  const Camera from_simple = Camera::load(simple_yml);
  const Camera from_json = Camera::load(simple_json);
  const std::string full_yml = temp_path("full.yml"), full_json = temp_path("full.json");
  from_simple.save(full_yml, "a test camera");
  from_simple.save(full_json);
  const Camera full = Camera::load(full_yml);
  const Camera full_from_json = Camera::load(full_json);
  const Camera direct = Camera::from_simple({768, 576, 800, 6, 30, 2, -15});
  for (double x = -5; x <= 5; x += 2.5)
    for (double y = 5; y <= 25; y += 5)
      for (double z : {0.0, 1.7}) {
        const cv::Point2d expected = direct.project({x, y, z});
        for (const Camera *c : {&from_simple, &from_json, &full, &full_from_json})
          EXPECT_LT(cv::norm(c->project({x, y, z}) - expected), 1e-9);
      }
  EXPECT_TRUE(full.distortion().empty());
  for (const auto &p : {simple_yml, simple_json, full_yml, full_json})
    std::remove(p.c_str());
}

TEST(Camera, FullFormRoundTripKeepsDistortionAndPose)
{
  const Camera camera = distorted_camera();
  const std::string path = temp_path("distorted.yml");
  camera.save(path);
  const Camera loaded = Camera::load(path);
  std::remove(path.c_str());
  EXPECT_EQ(loaded.distortion(), camera.distortion());
  EXPECT_EQ(loaded.image_size(), camera.image_size());
  EXPECT_LT(cv::norm(loaded.rvec() - camera.rvec()), 1e-15);
  EXPECT_LT(cv::norm(loaded.tvec() - camera.tvec()), 1e-15);
}

TEST(Camera, ReadsPlainJsonArrays)
{
  const std::string path = temp_path("plain.json");
  write_text(path, R"({"image_width": 640, "image_height": 480,
    "camera_matrix": [[600, 0, 319.5], [0, 600, 239.5], [0, 0, 1]],
    "distortion_coefficients": [],
    "rvec": [2.0071286397934789, 0, 0], "tvec": [0, 3.6252311481465997, 1.6904730469627978]})");
  const Camera camera = Camera::load(path);
  std::remove(path.c_str());
  EXPECT_NEAR((camera.centre() - Eigen::Vector3d(0, 0, 4)).norm(), 0, 1e-6);
}

TEST(Camera, ShippedExamplesLoad)
{
  if (source_dir().empty())
    GTEST_SKIP() << "LOCOMOTION_SOURCE_DIR is not set (run through meson test)";
  const Camera def = Camera::load(source_dir() + "/examples/cameras/default.yml");
  EXPECT_EQ(def.image_size(), cv::Size(640, 480));
  EXPECT_NEAR((def.centre() - Eigen::Vector3d(0, 0, 4)).norm(), 0, 1e-9);
  // As its comment says: every pixel sees the ground; the centre sees it 8.6 m ahead.
  EXPECT_TRUE(def.ground_point({0, 0}) && def.ground_point({639, 0}));
  EXPECT_NEAR(def.ground_point({319.5, 239.5})->y(), 4 / std::tan(25 * kDeg), 1e-9);
  const Camera simple = Camera::load(source_dir() + "/examples/cameras/simple-form.yml");
  EXPECT_NEAR((simple.centre() - Eigen::Vector3d(0, 0, 6)).norm(), 0, 1e-9);
  const auto ahead = simple.ground_point({383.5, 287.5});
  ASSERT_TRUE(ahead);
  const double range = 6 / std::tan(30 * kDeg);
  EXPECT_NEAR(
      (*ahead - Eigen::Vector3d(-range * std::sin(10 * kDeg), range * std::cos(10 * kDeg), 0))
          .norm(),
      0, 1e-9);
}

TEST(Camera, RejectsInvalidCameras)
{
  const cv::Matx33d k(600, 0, 320, 0, 600, 240, 0, 0, 1);
  const Camera good = Camera::from_simple({});
  EXPECT_THROW(Camera({640, 480}, cv::Matx33d(0, 0, 320, 0, 600, 240, 0, 0, 1), {}, good.rvec(),
                      good.tvec()),
               std::invalid_argument);
  EXPECT_THROW(Camera({640, 480}, k, {0.1, 0.2, 0.3}, good.rvec(), good.tvec()),
               std::invalid_argument);
  EXPECT_THROW(Camera({0, 480}, k, {}, good.rvec(), good.tvec()), std::invalid_argument);
  // Below the ground.
  EXPECT_THROW(Camera({640, 480}, k, {}, good.rvec(), -good.tvec()), std::invalid_argument);
  // Looking up at the sky: no pixel sees the ground.
  try {
    Camera::from_simple({640, 480, 600, 4, -60, 0, 0});
    ADD_FAILURE() << "a camera looking 60 degrees up was accepted";
  } catch (const std::invalid_argument &e) {
    EXPECT_NE(std::string(e.what()).find("sees no ground"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Camera::from_simple({640, 480, -1, 4, 20, 0, 0}), std::invalid_argument);
  EXPECT_THROW(Camera::from_simple({640, 480, 600, 0, 20, 0, 0}), std::invalid_argument);
}

TEST(Camera, BadFilesNameTheFileAndTheKey)
{
  const std::string header = "%YAML:1.0\n---\n";
  const std::string matrix3 = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ "
                              "600., 0., 320., 0., 600., 240., 0., 0., 1. ]\n";
  const std::string pose = "rvec: [2.0, 0., 0.]\ntvec: [0., 3.7, 1.4]\n";
  const std::string size = "image_width: 640\nimage_height: 480\n";

  std::string e = load_error("no-tvec.yml",
                             header + size + "camera_matrix: " + matrix3 + "rvec: [2.0, 0., 0.]\n");
  EXPECT_NE(e.find("\"tvec\""), std::string::npos) << e;
  EXPECT_NE(e.find("no-tvec.yml"), std::string::npos) << e;

  e = load_error("no-width.yml", header + "image_height: 480\ncamera_matrix: " + matrix3 + pose);
  EXPECT_NE(e.find("\"image_width\""), std::string::npos) << e;

  e = load_error("no-tilt.yml", header + size + "focal_length_px: 600\ncamera_height_m: 4\n");
  EXPECT_NE(e.find("\"tilt_deg\""), std::string::npos) << e;

  e = load_error("neither.yml", header + size + pose);
  EXPECT_NE(e.find("camera_matrix"), std::string::npos) << e;

  e = load_error("k2x2.yml", header + size + "camera_matrix: [[600, 0], [0, 600]]\n" + pose);
  EXPECT_NE(e.find("3x3"), std::string::npos) << e;

  e = load_error("rvec4.yml", header + size + "camera_matrix: " + matrix3 +
                                  "rvec: [2.0, 0., 0., 1.]\ntvec: [0., 3.7, 1.4]\n");
  EXPECT_NE(e.find("\"rvec\""), std::string::npos) << e;

  e = load_error("singular.yml",
                 header + size + "camera_matrix: [[0, 0, 320], [0, 0, 240], [0, 0, 1]]\n" + pose);
  EXPECT_NE(e.find("singular"), std::string::npos) << e;

  e = load_error("dist3.yml", header + size + "camera_matrix: " + matrix3 +
                                  "distortion_coefficients: [0.1, 0.2, 0.3]\n" + pose);
  EXPECT_NE(e.find("distortion_coefficients"), std::string::npos) << e;

  e = load_error("text.yml", header + size + "camera_matrix: hello\n" + pose);
  EXPECT_NE(e.find("\"camera_matrix\""), std::string::npos) << e;

  e = load_error("garbage.yml", "this is { not a camera");
  EXPECT_NE(e.find("garbage.yml"), std::string::npos) << e;

  EXPECT_THROW(Camera::load(temp_path("does-not-exist.yml")), std::runtime_error);
}

// One place tells the forms apart: FileStorage YAML and JSON go to the FileStorage reader, a
// PETS-style <Camera><Geometry/><Intrinsic/>... to the Tsai reader, whose errors then show. Other
// XML is refused before OpenCV's XML reader, which dereferences NULL on "<?xml v=" (fuzzing).
TEST(Camera, FileFormatIsDecidedInOnePlace)
{
  const std::string yml = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                          "focal_length_px: 600\ncamera_height_m: 4\ntilt_deg: 25\n";
  const std::string json = R"({"image_width": 640, "image_height": 480, "focal_length_px": 600,
    "camera_height_m": 4, "tilt_deg": 25})";
  const std::string opencv_xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n"
                                 "<image_width>640</image_width><image_height>480</image_height>"
                                 "<focal_length_px>600</focal_length_px><camera_height_m>4"
                                 "</camera_height_m><tilt_deg>25</tilt_deg></opencv_storage>\n";
  const std::string tsai_without_extrinsic =
      "<Camera name=\"x\"><Geometry width=\"768\" height=\"576\"/><Intrinsic focal=\"5\"/>"
      "</Camera>";
  EXPECT_EQ(camera_file_format(yml), CameraFileFormat::FileStorage);
  EXPECT_EQ(camera_file_format(json), CameraFileFormat::FileStorage);
  EXPECT_EQ(camera_file_format(opencv_xml), CameraFileFormat::FileStorage);
  EXPECT_EQ(camera_file_format(tsai_without_extrinsic), CameraFileFormat::TsaiXml);

  const Camera expected = Camera::from_simple({640, 480, 600, 4, 25, 0, 0});
  for (const std::string *text : {&yml, &json}) {
    const Camera c = parse_camera_file(*text, "memory");
    EXPECT_LT(cv::norm(c.project({1, 10, 0}) - expected.project({1, 10, 0})), 1e-9) << *text;
  }
  for (const std::string &xml :
       {opencv_xml, std::string("<?xml v="), std::string("\xEF\xBB\xBF<?xml v=\"1\"?>")}) {
    try {
      parse_camera_file(xml, "opencv.xml");
      ADD_FAILURE() << "FileStorage XML parsed: " << xml;
    } catch (const std::runtime_error &e) {
      EXPECT_NE(std::string(e.what()).find("opencv.xml: an XML camera file must be Tsai's"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(expected.save(temp_path("camera.xml")), std::runtime_error);
  EXPECT_THROW(expected.save(temp_path("camera.txt")), std::runtime_error);
  try {
    parse_camera_file(tsai_without_extrinsic, "view.xml");
    ADD_FAILURE() << "a Tsai XML without <Extrinsic> parsed";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("view.xml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("<Extrinsic>"), std::string::npos) << e.what();
  }
  for (const char *blank : {"", " \n\t\n"}) {
    try {
      parse_camera_file(blank, "blank.yml");
      ADD_FAILURE() << "an empty camera file parsed";
    } catch (const std::runtime_error &e) {
      EXPECT_NE(std::string(e.what()).find("blank.yml: empty camera file"), std::string::npos)
          << e.what();
    }
  }
  const std::string folder = temp_path("folder.yml");
  std::filesystem::create_directory(folder);
  try {
    Camera::load(folder);
    ADD_FAILURE() << "a folder loaded as a camera";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
  std::filesystem::remove(folder);
}

TEST(Camera, ResizedCameraProjectsToScaledPixels)
{
  const Camera cam = Camera::from_simple({768, 576, 800, 6.0, 30, 0, 10});
  const Camera half = cam.resized({384, 288});
  EXPECT_EQ(half.image_size(), cv::Size(384, 288));
  for (const Eigen::Vector3d &w :
       {Eigen::Vector3d(0, 10, 0), Eigen::Vector3d(2, 15, 1.7), Eigen::Vector3d(-3, 8, 0.5)}) {
    const cv::Point2d a = cam.project(w), b = half.project(w);
    EXPECT_NEAR(b.x, (a.x + 0.5) * 0.5 - 0.5, 1e-9);
    EXPECT_NEAR(b.y, (a.y + 0.5) * 0.5 - 0.5, 1e-9);
  }
  EXPECT_THROW(cam.resized({640, 640}), std::invalid_argument);
}
