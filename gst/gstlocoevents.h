/* gst-locomotion: the custom events between the elements: humantrack tells bgsub where people
 * stand (upstream) and tells the elements after it which camera and frame rate it used
 * (downstream, sticky).
 * Copyright (C) 2026 gst-locomotion developers
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#pragma once

#include <gst/gst.h>
#include <locomotion/camera.hpp>
#include <opencv2/core.hpp>

#include <memory>

#include <vector>

/* Name of the custom upstream event's structure. */
#define LOCO_HOLD_REGIONS_EVENT "locomotion-hold-regions"

/* An upstream event listing frame-pixel rectangles (of a frame_width × frame_height frame) in
 * which the background model must not learn: the people being tracked. */
GstEvent *loco_hold_regions_event_new (
    const std::vector<cv::Rect> &regions, int frame_width, int frame_height);

/* Reads such an event; FALSE for any other event. */
gboolean loco_hold_regions_event_parse (
    GstEvent *event, std::vector<cv::Rect> &regions, int &frame_width, int &frame_height);

/* Name of the custom upstream event's structure. */
#define LOCO_PERSON_HEIGHTS_EVENT "locomotion-person-heights"

/* An upstream event giving, per row of a frame_height-row frame, the image height (frame pixels)
 * of the shortest person humantrack accepts standing with the feet on that row (0 where the row
 * does not see the ground), from its camera: bgsub fits its clean-up to the people's size. */
GstEvent *loco_person_heights_event_new (const std::vector<double> &heights);

/* Reads such an event; FALSE for any other event or a malformed one. */
gboolean loco_person_heights_event_parse (GstEvent *event, std::vector<double> &heights);

/* Name of the sticky downstream event's structure. */
#define LOCO_CAMERA_EVENT "locomotion-camera"

/* A sticky downstream event carrying the camera of the negotiated frame size and the true frame
 * rate (fps_n = 0 when only the timestamps tell), so that the elements after humantrack need no
 * camera file of their own. */
GstEvent *loco_camera_event_new (const locomotion::Camera &camera, int fps_n, int fps_d);

/* Reads such an event; FALSE for any other event or a malformed one. */
gboolean loco_camera_event_parse (
    GstEvent *event, std::unique_ptr<locomotion::Camera> &camera, int &fps_n, int &fps_d);
