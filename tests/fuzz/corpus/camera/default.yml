%YAML:1.0
---
# Default camera of gst-locomotion, used when no camera file is given (full form).
# A 640x480 view, focal length 600 px (56 degrees across), no lens distortion, principal point at
# the image centre, standing at world (0, 0, 4) metres and looking along +Y, tilted 25 degrees down
# from horizontal: the horizon lies just above the top of the image, so every pixel sees the ground
# (the image centre sees the ground 8.6 m ahead). World in metres, Z up, ground Z = 0.
# Written by locomotion::Camera::save from SimpleCameraSpec{640, 480, 600, 4.0, 25}.
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 600., 0., 3.1950000000000000e+02, 0., 600.,
       2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 0
   cols: 1
   dt: d
   data: []
rvec: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 2.0071286397934789e+00, 0., 0. ]
tvec: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 3.6252311481465997e+00, 1.6904730469627978e+00 ]
