// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_render.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace locomotion
{

namespace
{

constexpr float kFar = std::numeric_limits<float>::infinity();

// A capsule's ends in the image, with radii in pixels and depths along the optical axis.
struct ImageCapsule {
  cv::Point2d a, b;
  double ra = 0, rb = 0; // px
  double za = 0, zb = 0; // m
  bool valid = false;
};

double camera_depth(const Camera &cam, const Eigen::Vector3d &p)
{
  const cv::Vec3d &t = cam.tvec();
  return cam.rotation().row(2).dot(p) + t[2];
}

// The pixel radius of a sphere is f·R/z; exact for the pinhole model, close enough with the
// small lens distortion of real calibrations (a few per cent at the image edge).
ImageCapsule to_image(const Camera &cam, const Eigen::Vector3d &a, const Eigen::Vector3d &b,
                      double ra, double rb)
{
  ImageCapsule c;
  c.za = camera_depth(cam, a);
  c.zb = camera_depth(cam, b);
  if (c.za < 0.05 || c.zb < 0.05)
    return c; // at or behind the camera plane
  const double f = 0.5 * (cam.camera_matrix()(0, 0) + cam.camera_matrix()(1, 1));
  c.a = cam.project(a);
  c.b = cam.project(b);
  c.ra = f * ra / c.za;
  c.rb = f * rb / c.zb;
  c.valid = std::isfinite(c.a.x) && std::isfinite(c.b.x);
  return c;
}

cv::Rect capsule_box(const ImageCapsule &c)
{
  const double r = std::max(c.ra, c.rb) + 1.0;
  const int x0 = int(std::floor(std::min(c.a.x, c.b.x) - r));
  const int y0 = int(std::floor(std::min(c.a.y, c.b.y) - r));
  const int x1 = int(std::ceil(std::max(c.a.x, c.b.x) + r));
  const int y1 = int(std::ceil(std::max(c.a.y, c.b.y) + r));
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

// Calls fn(x, y, t, v, coverage) for each pixel of `area` inside the tapered capsule: t in
// [0, 1] along the axis, v in [-1, 1] across it (signed by side), coverage for anti-aliasing.
template <typename F> void rasterise(const ImageCapsule &c, const cv::Rect &area, F fn)
{
  const cv::Rect box = capsule_box(c) & area;
  const cv::Point2d ab = c.b - c.a;
  const double len2 = ab.dot(ab);
  const cv::Point2d n =
      len2 > 1e-12 ? cv::Point2d(-ab.y, ab.x) / std::sqrt(len2) : cv::Point2d(0, 1);
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) {
      const cv::Point2d p(x, y);
      const cv::Point2d ap = p - c.a;
      const double t = len2 > 1e-12 ? std::clamp(ap.dot(ab) / len2, 0.0, 1.0) : 0.0;
      const cv::Point2d d = ap - t * ab;
      const double dist = std::sqrt(d.dot(d));
      const double r = c.ra + t * (c.rb - c.ra);
      if (dist > r + 0.5 || r <= 0)
        continue;
      const double cover = std::clamp(r - dist + 0.5, 0.0, 1.0);
      const double v = std::min(dist / r, 1.0) * (d.dot(n) < 0 ? -1.0 : 1.0);
      fn(x, y, t, v, cover);
    }
}

cv::Vec3f colour_of(const Clothing &c, Cover cover)
{
  cv::Vec3b v = cover == Cover::Shirt      ? c.shirt
                : cover == Cover::Trousers ? c.trousers
                : cover == Cover::Shoes    ? c.shoes
                                           : c.skin;
  return cv::Vec3f(v[0], v[1], v[2]);
}

Eigen::Vector3d lerp(const Eigen::Vector3d &a, const Eigen::Vector3d &b, double w)
{
  return a + w * (b - a);
}

} // namespace

std::vector<BodyPart> body_parts(const Pose &p, const double h)
{
  const Eigen::Vector3d up = (p[Joint::Head] - p[Joint::Neck]).normalized();
  const Eigen::Vector3d trunk_up = (p[Joint::Neck] - p[Joint::Hips]).normalized();
  std::vector<BodyPart> parts;
  auto add = [&](Eigen::Vector3d a, Eigen::Vector3d b, double ra, double rb, Cover cover) {
    parts.push_back({a, b, ra * h, rb * h, cover});
  };
  // Radii as fractions of stature, after anthropometric segment widths (Drillis & Contini):
  // the torso is two capsules side by side so it is wider than deep.
  for (auto [hip, shoulder] :
       {std::pair{Joint::LHip, Joint::LShoulder}, std::pair{Joint::RHip, Joint::RShoulder}}) {
    add(lerp(p[Joint::Hips], p[hip], 0.45) + 0.06 * h * trunk_up,
        lerp(p[Joint::Neck], p[shoulder], 0.4) - 0.035 * h * trunk_up, 0.058, 0.06, Cover::Shirt);
  }
  add(p[Joint::LHip], p[Joint::RHip], 0.066, 0.066, Cover::Trousers);
  add(p[Joint::Neck], p[Joint::Head], 0.03, 0.03, Cover::Skin);
  add(p[Joint::Head] + 0.065 * h * up, p[Joint::Head] + 0.115 * h * up, 0.055, 0.056, Cover::Head);
  for (auto [s, e, w] : {std::tuple{Joint::LShoulder, Joint::LElbow, Joint::LWrist},
                         std::tuple{Joint::RShoulder, Joint::RElbow, Joint::RWrist}}) {
    add(p[s], p[e], 0.03, 0.026, Cover::Shirt);
    add(p[e], p[w], 0.024, 0.02, Cover::Skin);
    const Eigen::Vector3d fore = (p[w] - p[e]).normalized();
    add(p[w], p[w] + 0.06 * h * fore, 0.021, 0.018, Cover::Skin);
  }
  for (auto [hip, knee, ankle, toe] :
       {std::tuple{Joint::LHip, Joint::LKnee, Joint::LAnkle, Joint::LToe},
        std::tuple{Joint::RHip, Joint::RKnee, Joint::RAnkle, Joint::RToe}}) {
    add(p[hip], p[knee], 0.05, 0.034, Cover::Trousers);
    add(p[knee], p[ankle], 0.032, 0.024, Cover::Trousers);
    const Eigen::Vector3d foot = p[toe] - p[ankle];
    add(p[ankle] - 0.15 * foot, p[toe] + 0.25 * foot, 0.024, 0.02, Cover::Shoes);
  }
  // Mocap files disagree by a few cm on where the floor is: nothing may go below it.
  for (BodyPart &b : parts) {
    b.a.z() = std::max(b.a.z(), b.radius_a);
    b.b.z() = std::max(b.b.z(), b.radius_b);
  }
  return parts;
}

Clothing person_clothing(const ScenePerson &person, std::uint64_t seed)
{
  if (person.clothing)
    return *person.clothing;
  static const cv::Vec3b shirts[] = {{200, 40, 40},  {40, 90, 200},   {230, 200, 60},
                                     {40, 160, 80},  {240, 240, 235}, {150, 60, 170},
                                     {240, 130, 30}, {60, 190, 200}};
  static const cv::Vec3b trousers[] = {{40, 45, 70}, {30, 30, 32},    {110, 90, 60},
                                       {70, 75, 80}, {150, 140, 120}, {20, 60, 110}};
  static const cv::Vec3b skins[] = {
      {230, 190, 160}, {200, 150, 115}, {150, 100, 70}, {100, 65, 45}};
  static const cv::Vec3b hair[] = {{30, 25, 20}, {90, 60, 30}, {200, 170, 100}, {60, 60, 60}};
  cv::RNG rng(seed * 7919u + std::uint64_t(person.id) * 104729u + 17u);
  Clothing c;
  c.shirt = shirts[rng.uniform(0, 8)];
  c.trousers = trousers[rng.uniform(0, 6)];
  c.skin = skins[rng.uniform(0, 4)];
  c.shoes = {35, 30, 28};
  c.hair = hair[rng.uniform(0, 4)];
  return c;
}

PersonSprite draw_person(const Camera &cam, const std::vector<BodyPart> &parts,
                         const Clothing &clothing, const Eigen::Vector2d &ahead_xy,
                         const LightSpec &light)
{
  std::vector<ImageCapsule> caps;
  PersonSprite s;
  for (const BodyPart &part : parts) {
    caps.push_back(to_image(cam, part.a, part.b, part.radius_a, part.radius_b));
    if (caps.back().valid)
      s.box |= capsule_box(caps.back());
  }
  // A person filling far more than the frame (walking into the lens) is drawn only near it.
  const cv::Size size = cam.image_size();
  // Half a frame of margin keeps most of a body that leaves the picture, for its visible
  // fraction, while bounding the sprite's memory.
  const cv::Rect limit(-size.width / 2, -size.height / 2, 2 * size.width, 2 * size.height);
  s.box &= limit;
  s.colour.create(std::max(1, s.box.height), std::max(1, s.box.width));
  s.colour.setTo(cv::Scalar::all(0));
  s.depth.create(s.colour.size());
  s.depth.setTo(kFar);
  s.alpha.create(s.colour.size());
  s.alpha.setTo(0);
  if (s.box.empty())
    return s;

  const Eigen::Vector3d to_light = -light.direction.normalized();
  const Eigen::Vector3d ahead(ahead_xy.x(), ahead_xy.y(), 0.0);
  const Eigen::Vector3d eye = cam.centre();
  const double stripe_m = 0.07;
  const double sector = M_PI / 3;
  for (size_t i = 0; i < parts.size(); ++i) {
    const ImageCapsule &c = caps[i];
    if (!c.valid)
      continue;
    const BodyPart &part = parts[i];
    const Eigen::Vector3d axis_v = part.b - part.a;
    const double length = axis_v.norm();
    const Eigen::Vector3d axis =
        length > 1e-9 ? Eigen::Vector3d(axis_v / length) : Eigen::Vector3d::UnitZ();
    // Limb frame for the texture: reference = the body's facing made perpendicular to the limb.
    Eigen::Vector3d ref = ahead - ahead.dot(axis) * axis;
    if (ref.norm() < 1e-6)
      ref = Eigen::Vector3d::UnitZ() - axis.z() * axis;
    ref.normalize();
    const Eigen::Vector3d ref2 = axis.cross(ref);
    // Which world side the image's +v side is: project a point offset to one side.
    const Eigen::Vector3d mid = 0.5 * (part.a + part.b);
    Eigen::Vector3d view = (eye - mid).normalized();
    Eigen::Vector3d front = view - view.dot(axis) * axis;
    front = front.norm() > 1e-9 ? Eigen::Vector3d(front.normalized()) : view;
    const Eigen::Vector3d side = axis.cross(front);
    const cv::Point2d ab = c.b - c.a;
    const cv::Point2d n2 =
        cv::norm(ab) > 1e-9 ? cv::Point2d(-ab.y, ab.x) / cv::norm(ab) : cv::Point2d(0, 1);
    const cv::Point2d shifted = cam.project(mid + 0.05 * side) - cam.project(mid);
    const double side_sign = shifted.dot(n2) < 0 ? -1.0 : 1.0;
    const cv::Vec3f base = colour_of(clothing, part.cover);
    const cv::Vec3f hair(clothing.hair[0], clothing.hair[1], clothing.hair[2]);

    rasterise(c, s.box, [&](int x, int y, double t, double v, double cover) {
      const double sin_a = v * side_sign, cos_a = std::sqrt(std::max(0.0, 1.0 - v * v));
      const double radius = part.radius_a + t * (part.radius_b - part.radius_a);
      const double z = c.za + t * (c.zb - c.za) - radius * cos_a;
      const int lx = x - s.box.x, ly = y - s.box.y;
      float &zd = s.depth(ly, lx);
      if (z >= zd && s.alpha(ly, lx) >= 0.99f)
        return;
      const Eigen::Vector3d normal = cos_a * front + sin_a * side;
      const double shade =
          0.3 + 0.5 * std::max(0.0, normal.dot(to_light)) + 0.25 * std::max(0.0, normal.dot(view));
      cv::Vec3f col = base;
      const double around = std::atan2(normal.dot(ref2), normal.dot(ref));
      if (part.cover == Cover::Head) {
        // Hair over the top and the back of the head.
        if (t > 0.55 || normal.dot(ahead) < -0.2)
          col = hair;
      } else if (part.cover != Cover::Skin) {
        const int band = int(std::floor(t * length / stripe_m));
        const int sect = int(std::floor((around + M_PI) / sector));
        col *= ((band + sect) & 1) ? 0.78f : 1.0f;
      }
      if (z < zd) {
        zd = float(z);
        s.colour(ly, lx) = col * float(shade);
      }
      s.alpha(ly, lx) = std::max(s.alpha(ly, lx), float(cover));
    });
  }
  cv::Mat1b solid = s.alpha >= 0.5f;
  s.area = cv::countNonZero(solid);
  cv::Rect tight = cv::boundingRect(solid);
  s.silhouette = tight + s.box.tl();
  return s;
}

void draw_shadow(cv::Mat3f &image, const Camera &cam, const std::vector<BodyPart> &parts,
                 const LightSpec &light)
{
  if (light.shadow_strength <= 0)
    return;
  const Eigen::Vector3d l = light.direction;
  auto on_ground = [&](const Eigen::Vector3d &p) {
    return Eigen::Vector3d(p - l * (p.z() / l.z()));
  };
  std::vector<ImageCapsule> caps;
  cv::Rect box;
  double px_per_m = 0;
  for (const BodyPart &part : parts) {
    // Flattened onto the ground, a capsule keeps its width across the light direction.
    ImageCapsule c =
        to_image(cam, on_ground(part.a), on_ground(part.b), part.radius_a, part.radius_b);
    if (!c.valid)
      continue;
    caps.push_back(c);
    box |= capsule_box(c);
    px_per_m = std::max(px_per_m, std::max(c.ra / part.radius_a, c.rb / part.radius_b));
  }
  const double sigma = std::max(0.5, light.shadow_blur_m * px_per_m);
  const int margin = int(std::ceil(3 * sigma)) + 1;
  box = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
        cv::Rect(cv::Point(0, 0), image.size());
  if (box.empty())
    return;
  cv::Mat1f mask(box.size(), 0.0f);
  for (const ImageCapsule &c : caps)
    rasterise(c, box, [&](int x, int y, double, double, double cover) {
      float &m = mask(y - box.y, x - box.x);
      m = std::max(m, float(cover));
    });
  cv::GaussianBlur(mask, mask, cv::Size(), sigma);
  cv::Mat3f roi = image(box);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      roi(y, x) *= float(1.0 - light.shadow_strength * mask(y, x));
}

void composite(cv::Mat3f &image, cv::Mat1f &zbuffer, cv::Mat1b &labels, const PersonSprite &s,
               std::uint8_t label)
{
  const cv::Rect area = s.box & cv::Rect(cv::Point(0, 0), image.size());
  for (int y = area.y; y < area.y + area.height; ++y)
    for (int x = area.x; x < area.x + area.width; ++x) {
      const int lx = x - s.box.x, ly = y - s.box.y;
      const float a = s.alpha(ly, lx);
      if (a <= 0 || s.depth(ly, lx) >= zbuffer(y, x))
        continue;
      image(y, x) = image(y, x) * (1.0f - a) + s.colour(ly, lx) * a;
      if (a >= 0.5f) {
        zbuffer(y, x) = s.depth(ly, lx);
        labels(y, x) = label;
      }
    }
}

} // namespace locomotion
