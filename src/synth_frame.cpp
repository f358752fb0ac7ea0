// SPDX-License-Identifier: LGPL-2.1-or-later
#include "locomotion/synth_frame.hpp"

#include "locomotion/synth_render.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace locomotion
{

SceneRenderer::SceneRenderer(const Scene &scene)
    : scene_(scene), background_(scene_background(scene)), degrader_(scene.degradations, scene.seed)
{
  ClipLibrary clips;
  for (const ScenePerson &p : scene_.people) {
    states_.push_back(simulate_person(p, scene_, clips));
    clothing_.push_back(person_clothing(p, scene_.seed));
  }
}

RenderedFrame SceneRenderer::render(int frame) const
{
  if (frame < 0 || frame >= frame_count())
    throw std::out_of_range("SceneRenderer::render: frame " + std::to_string(frame) +
                            " outside 0.." + std::to_string(frame_count() - 1));
  const Camera &cam = scene_.camera;
  const cv::Size size = cam.image_size();
  cv::Mat3f image = background_.clone();
  cv::Mat1f zbuffer(size, std::numeric_limits<float>::infinity());
  cv::Mat1b labels(size, uchar(0));

  struct Drawn {
    size_t person;
    PersonSprite sprite;
    double depth;
  };
  std::vector<Drawn> drawn;
  for (size_t p = 0; p < states_.size(); ++p) {
    const PersonState &st = states_[p][size_t(frame)];
    if (!st.present)
      continue;
    const std::vector<BodyPart> parts = body_parts(st.world, scene_.people[p].height);
    draw_shadow(image, cam, parts, scene_.light);
    const Eigen::Vector2d ahead(std::cos(st.heading), std::sin(st.heading));
    PersonSprite sprite = draw_person(cam, parts, clothing_[p], ahead, scene_.light);
    const double depth = (cam.rotation() * st.world[Joint::Hips]).z() + cam.tvec()[2];
    if (depth > 0.05)
      drawn.push_back({p, std::move(sprite), depth});
  }
  // Far to near, so the edges of nearer people blend over farther ones.
  std::sort(drawn.begin(), drawn.end(),
            [](const Drawn &a, const Drawn &b) { return a.depth > b.depth; });
  for (const Drawn &d : drawn)
    composite(image, zbuffer, labels, d.sprite, std::uint8_t(scene_.people[d.person].id));

  RenderedFrame out;
  cv::Mat3b rgb = degrader_.apply(image, frame);
  cv::cvtColor(rgb, out.bgr, cv::COLOR_RGB2BGR);
  out.labels = degrader_.shake_mask(labels, frame);
  out.truth.frame = frame;
  out.truth.pts = std::llround(frame * 1e9 / scene_.fps);

  const cv::Point2d shake = degrader_.jitter(frame);
  const cv::Point shake_px(int(std::lround(shake.x)), int(std::lround(shake.y)));
  const cv::Rect image_rect(cv::Point(0, 0), size);
  std::sort(drawn.begin(), drawn.end(),
            [&](const Drawn &a, const Drawn &b) { return a.person < b.person; });
  for (const Drawn &d : drawn) {
    const cv::Rect box = d.sprite.silhouette & image_rect;
    if (box.empty() || d.sprite.area == 0)
      continue; // nowhere in the picture
    const ScenePerson &person = scene_.people[d.person];
    const PersonState &st = states_[d.person][size_t(frame)];
    TruthTrack t;
    t.id = person.id;
    t.bbox = ((box + shake_px) & image_rect);
    t.ground = st.ground;
    t.height = person.height;
    t.speed = st.speed;
    t.heading = st.heading;
    t.mode = st.mode;
    t.phi = st.mode == Mode::Stand ? 0.0 : st.phi;
    t.phase = st.mode == Mode::Stand ? 0 : std::min(kPhases - 1, int(std::floor(t.phi * kPhases)));
    t.state = state_of(st.mode, t.phase);
    for (size_t j = 0; j < size_t(kJointCount); ++j)
      t.joints2d[j] = cam.project(st.world.joints[j]) + shake;
    t.visible = double(cv::countNonZero(labels == uchar(person.id))) / double(d.sprite.area);
    out.truth.tracks.push_back(t);
  }
  return out;
}

} // namespace locomotion
