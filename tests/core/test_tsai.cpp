// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/tsai.hpp"

#include "locomotion/camera_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

using namespace locomotion;

namespace
{

// ../shared beside the checkout, or "" where it is absent (e.g. a user's own checkout).
std::string shared_dir()
{
  const char *dir = std::getenv("LOCOMOTION_SHARED_DIR");
  if (!dir || !std::filesystem::exists(std::string(dir) + "/pets09/View_001.xml"))
    return "";
  return dir;
}

std::string source_dir()
{
  const char *dir = std::getenv("LOCOMOTION_SOURCE_DIR");
  return dir ? dir : "";
}

// PETS 2009 view 1 as View_001.xml gives it (copied here so the model tests need no file).
TsaiCamera pets_view1()
{
  TsaiCamera t;
  t.width = 768;
  t.height = 576;
  t.ncx = 795;
  t.nfx = 752;
  t.dx = 4.85e-3;
  t.dy = 4.65e-3;
  t.dpx = 5.1273271277e-03;
  t.dpy = 4.65e-3;
  t.focal = 5.5549183034;
  t.kappa1 = 5.1113043639e-03;
  t.cx = 3.2422149053e+02;
  t.cy = 2.8256650051e+02;
  t.sx = 1.0937855397;
  t.tx = 8.2873214225e+02;
  t.ty = -3.1754796051e+03;
  t.tz = 3.5469298547e+04;
  t.rx = 2.0405458695;
  t.ry = -8.9337703748e-01;
  t.rz = -4.3056124791e-01;
  return t;
}

Eigen::Vector3d tsai_centre_mm(const TsaiCamera &t)
{
  return -tsai_rotation(t).transpose() * Eigen::Vector3d(t.tx, t.ty, t.tz);
}

} // namespace

TEST(Tsai, ReadsPetsCalibrationXml)
{
  if (shared_dir().empty())
    GTEST_SKIP() << "../shared/pets09/View_001.xml is not there (LOCOMOTION_SHARED_DIR)";
  const TsaiCamera t = read_tsai_xml(shared_dir() + "/pets09/View_001.xml");
  const TsaiCamera expected = pets_view1();
  EXPECT_EQ(t.width, 768);
  EXPECT_EQ(t.height, 576);
  EXPECT_DOUBLE_EQ(t.dpx, expected.dpx);
  EXPECT_DOUBLE_EQ(t.focal, expected.focal);
  EXPECT_DOUBLE_EQ(t.kappa1, expected.kappa1);
  EXPECT_DOUBLE_EQ(t.sx, expected.sx);
  EXPECT_DOUBLE_EQ(t.tz, expected.tz);
  EXPECT_DOUBLE_EQ(t.rz, expected.rz);
}

TEST(Tsai, OpticalAxisProjectsToThePrincipalPoint)
{
  const TsaiCamera t = pets_view1();
  const Eigen::Vector3d axis = tsai_rotation(t).transpose() * Eigen::Vector3d::UnitZ();
  const cv::Point2d p = tsai_project(t, tsai_centre_mm(t) + 20000 * axis);
  EXPECT_NEAR(p.x, t.cx, 1e-9);
  EXPECT_NEAR(p.y, t.cy, 1e-9);
}

TEST(Tsai, DistortionPullsPointsTowardsTheCentreForPositiveKappa)
{
  // Xu = Xd (1 + kappa1 Rd²): with kappa1 > 0 the distorted image is closer to the centre.
  TsaiCamera t = pets_view1();
  TsaiCamera pinhole = t;
  pinhole.kappa1 = 0;
  const auto ground = tsai_backproject(pinhole, {700, 500}, 0);
  ASSERT_TRUE(ground);
  const cv::Point2d undistorted = tsai_project(pinhole, *ground);
  const cv::Point2d distorted = tsai_project(t, *ground);
  EXPECT_NEAR(undistorted.x, 700, 1e-6);
  const cv::Point2d c(t.cx, t.cy);
  EXPECT_LT(cv::norm(distorted - c), cv::norm(undistorted - c));
  // And the sensor radii satisfy Tsai's equation.
  const double xd = t.dpx * (distorted.x - t.cx) / t.sx, yd = t.dpy * (distorted.y - t.cy);
  const double xu = t.dpx * (undistorted.x - t.cx) / t.sx;
  EXPECT_NEAR(xd * (1 + t.kappa1 * (xd * xd + yd * yd)), xu, 1e-9);
}

TEST(Tsai, BackProjectionInvertsProjection)
{
  const TsaiCamera t = pets_view1();
  for (double v = 0; v < 576; v += 48)
    for (double u = 0; u < 768; u += 48)
      for (double z : {0.0, 1700.0}) {
        const auto w = tsai_backproject(t, {u, v}, z);
        ASSERT_TRUE(w);
        EXPECT_NEAR(w->z(), z, 1e-6);
        const cv::Point2d p = tsai_project(t, *w);
        EXPECT_NEAR(p.x, u, 1e-6);
        EXPECT_NEAR(p.y, v, 1e-6);
      }
}

TEST(Tsai, PetsCameraStandsSevenMetresUp)
{
  const TsaiCamera t = pets_view1();
  EXPECT_NEAR(tsai_centre_mm(t).z() / 1000, 7.1, 0.1); // the README: about 7.1 m
  const TsaiFit fit = fit_tsai_camera(t);
  EXPECT_NEAR(fit.camera.centre().z(), 7.07, 0.01);
  EXPECT_LT((fit.camera.centre() - tsai_centre_mm(t) / 1000).norm(), 0.05);
}

TEST(Tsai, OpenCvFitReprojectsWithinHalfAPixelOverTheImage)
{
  const TsaiCamera t = pets_view1();
  const TsaiFit fit = fit_tsai_camera(t);
  EXPECT_GT(fit.points, 1000);
  EXPECT_LT(fit.rms_px, 0.5);
  EXPECT_LT(fit.max_px, 0.5);
  // On points the fit never saw: a finer, shifted grid at heights between the fitting ones.
  double worst = 0, sum_sq = 0;
  int n = 0;
  for (double v = 5; v < 576; v += 11)
    for (double u = 3; u < 768; u += 11)
      for (double z_mm : {0.0, 500.0, 1500.0}) {
        const auto w = tsai_backproject(t, {u, v}, z_mm);
        ASSERT_TRUE(w);
        const double e = cv::norm(fit.camera.project(*w / 1000) - cv::Point2d(u, v));
        worst = std::max(worst, e);
        sum_sq += e * e;
        ++n;
      }
  const double rms = std::sqrt(sum_sq / n);
  RecordProperty("validation_rms_px", std::to_string(rms));
  RecordProperty("validation_max_px", std::to_string(worst));
  EXPECT_LT(worst, 0.5);
  EXPECT_LT(rms, 0.1);
  // And back-projection agrees on the ground: the fitted camera finds Tsai's ground points.
  for (double v = 20; v < 576; v += 100)
    for (double u = 20; u < 768; u += 100) {
      const auto tsai_ground = tsai_backproject(t, {u, v}, 0);
      const auto ours = fit.camera.ground_point({u, v});
      ASSERT_TRUE(ours);
      EXPECT_LT((*ours - *tsai_ground / 1000).norm(), 0.02) << u << ", " << v;
    }
}

TEST(Tsai, CameraLoadReadsTheXmlAndTheShippedFileMatchesIt)
{
  if (shared_dir().empty() || source_dir().empty())
    GTEST_SKIP() << "../shared/pets09/View_001.xml is not there (LOCOMOTION_SHARED_DIR), or "
                    "LOCOMOTION_SOURCE_DIR is not set (run through meson test)";
  const Camera derived = Camera::load(shared_dir() + "/pets09/View_001.xml");
  const Camera shipped = Camera::load(source_dir() + "/examples/cameras/pets09-view001.yml");
  EXPECT_EQ(shipped.image_size(), cv::Size(768, 576));
  for (double x = -10; x <= 10; x += 2)
    for (double y = -10; y <= 10; y += 2)
      for (double z : {0.0, 1.8})
        EXPECT_LT(cv::norm(shipped.project({x, y, z}) - derived.project({x, y, z})), 0.01);
}

TEST(Tsai, BadXmlNamesTheElementAndAttribute)
{
  const std::string good = "<Camera name=\"x\"><Geometry width=\"768\" height=\"576\" ncx=\"795\" "
                           "nfx=\"752\" dx=\"0.00485\" dy=\"0.00465\" dpx=\"0.0051\" "
                           "dpy=\"0.00465\"/><Intrinsic focal=\"5.55\" kappa1=\"0.005\" "
                           "cx=\"324\" cy=\"282\" sx=\"1.09\"/><Extrinsic tx=\"828\" ty=\"-3175\" "
                           "tz=\"35469\" rx=\"2.04\" ry=\"-0.89\" rz=\"-0.43\"/></Camera>";
  EXPECT_EQ(camera_file_format(good), CameraFileFormat::TsaiXml);
  EXPECT_NO_THROW(parse_tsai_xml(good, "good.xml"));
  auto error = [](const std::string &text) {
    try {
      parse_tsai_xml(text, "bad.xml");
    } catch (const std::runtime_error &e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string no_kappa = good;
  no_kappa.replace(no_kappa.find("kappa1"), 6, "kappaX");
  std::string e = error(no_kappa);
  EXPECT_NE(e.find("kappa1"), std::string::npos) << e;
  EXPECT_NE(e.find("<Intrinsic>"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.xml"), std::string::npos) << e;
  std::string bad_number = good;
  bad_number.replace(bad_number.find("\"35469\""), 7, "\"35x69\"");
  e = error(bad_number);
  EXPECT_NE(e.find("tz"), std::string::npos) << e;
  std::string no_extrinsic = good.substr(0, good.find("<Extrinsic")) + "</Camera>";
  e = error(no_extrinsic);
  EXPECT_NE(e.find("<Extrinsic>"), std::string::npos) << e;
  EXPECT_THROW(read_tsai_xml("/nonexistent/View_001.xml"), std::runtime_error);
}

// A hostile camera file must not crash the reader: the former std::regex scan recursed once per
// character and overflowed the stack on a 100 kB attribute.
TEST(Tsai, LongAttributesAndJunkDoNotOverflowTheStack)
{
  const std::string junk(1 << 20, 'a');
  const std::string text = "<Camera><Geometry width=\"768\" note=\"" + junk + "\" " + junk +
                           " height = \"576\" ncx=\"795\" nfx=\"752\" dx=\"0.00485\" "
                           "dy=\"0.00465\" dpx=\"0.0051\" dpy=\"0.00465\"/><Intrinsic "
                           "focal=\"5.55\" kappa1=\"0.005\" cx=\"324\" cy=\"282\" "
                           "sx=\"1.09\"/><Extrinsic tx=\"828\" ty=\"-3175\" tz=\"35469\" "
                           "rx=\"2.04\" ry=\"-0.89\" rz=\"-0.43\"/></Camera>";
  const TsaiCamera t = parse_tsai_xml(text, "long.xml");
  EXPECT_EQ(t.width, 768);
  EXPECT_EQ(t.height, 576);
  EXPECT_DOUBLE_EQ(t.rz, -0.43);
  // An unclosed value and an element without '>' are refused with the element named.
  EXPECT_THROW(parse_tsai_xml("<Geometry width=\"" + junk, "open.xml"), std::runtime_error);
  try {
    parse_tsai_xml("<Camera><Geometry " + junk, "open.xml");
    ADD_FAILURE() << "an element without '>' parsed";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("no <Geometry> element"), std::string::npos) << e.what();
  }
}
