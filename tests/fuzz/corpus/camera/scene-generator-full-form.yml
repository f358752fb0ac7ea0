%YAML:1.0
---
# Camera of the generated scene bench/tuning/transitions_tune.json (written by locomotion-scene).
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
   data: [ 1.9547687622336487e+00, 0., 0. ]
tvec: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 3.8941721891805074e+00, 1.5733476923468306e+00 ]
