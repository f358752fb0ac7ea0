// SPDX-License-Identifier: LGPL-2.1-or-later
// Drawing the scene generator's people: shaded, textured capsules, depth order and shadows.
#pragma once

#include "locomotion/camera.hpp"
#include "locomotion/skeleton.hpp"
#include "locomotion/synth_scene.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace locomotion
{

// What a body part is covered with; decides its colour and texture.
enum class Cover { Shirt, Trousers, Skin, Shoes, Head };

// A body part drawn as a tapered capsule between two world points (m).
struct BodyPart {
  Eigen::Vector3d a, b;
  double radius_a = 0, radius_b = 0; // m
  Cover cover = Cover::Shirt;
};

// The body parts of a pose (world frame) for a person of the given stature: torso, pelvis,
// neck, head, arms, hands, legs and feet. No part reaches below the ground.
std::vector<BodyPart> body_parts(const Pose &world, double height);

// Clothing for a person: the scene's if given, else colours drawn from the seed and the id.
Clothing person_clothing(const ScenePerson &person, std::uint64_t seed);

// A person drawn alone over its own box: colour (RGB, 0-255), depth (m along the optical axis;
// +inf where empty) and coverage (0-1, anti-aliased edges).
struct PersonSprite {
  cv::Rect box; // image pixels the sprite covers (may extend past the image)
  cv::Mat3f colour;
  cv::Mat1f depth;
  cv::Mat1f alpha;
  cv::Rect silhouette; // tight box of the pixels with coverage >= 0.5 (image pixels)
  int area = 0;        // pixels with coverage >= 0.5, inside the image or not
};

// Draws the parts with a z-buffer, so nearer limbs hide farther ones. Texture (bands along each
// limb and sectors around it) is fixed to the limb, with `ahead` (the body's facing on the
// ground) as the reference for the angle around it, so the texture moves with the limb.
PersonSprite draw_person(const Camera &camera, const std::vector<BodyPart> &parts,
                         const Clothing &clothing, const Eigen::Vector2d &ahead,
                         const LightSpec &light);

// Darkens an RGB float image where the parts' shadow falls on the ground (Z = 0), the parts
// projected along the light direction, with a soft edge.
void draw_shadow(cv::Mat3f &image, const Camera &camera, const std::vector<BodyPart> &parts,
                 const LightSpec &light);

// Draws a sprite into an image where it is nearer than what the z-buffer holds (blending its
// edges), and writes `label` into `labels` where its coverage there is at least 0.5. Draw sprites
// far to near so that edges blend over what is behind them.
void composite(cv::Mat3f &image, cv::Mat1f &zbuffer, cv::Mat1b &labels, const PersonSprite &sprite,
               std::uint8_t label);

} // namespace locomotion
