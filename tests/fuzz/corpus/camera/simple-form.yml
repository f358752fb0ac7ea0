%YAML:1.0
---
# A camera file in the simple form (see include/locomotion/camera.hpp, SimpleCameraSpec):
# the camera stands at world (0, 0, camera_height_m) metres and looks along +Y when pan_deg = 0;
# tilt_deg pitches it down from horizontal, pan_deg turns it counter-clockwise seen from above,
# roll_deg turns it clockwise about its optical axis as seen from behind the camera.
# The principal point is the image centre and there is no lens distortion.
# This one: a 768x576 view from 6 m up, tilted 30 degrees down and panned 10 degrees left.
image_width: 768
image_height: 576
focal_length_px: 800.0
camera_height_m: 6.0
tilt_deg: 30.0
roll_deg: 0.0
pan_deg: 10.0
