%YAML:1.0
---
# PETS 2009 S2.L1 view 1 (vtest.avi, 768x576), full form, world in metres, Z up, ground Z = 0.
# Fitted by locomotion::fit_tsai_camera to the official Tsai calibration ../shared/pets09/View_001.xml
# (PETS 2009 dataset, University of Reading): fx, fy, cx, cy, k1, k2 and the pose fitted to ground
# points and points 1 m and 2 m above them; reprojection error against Tsai's model 0.001 px RMS,
# 0.012 px at worst. The camera stands 7.07 m above the ground. test_tsai re-derives this file.
image_width: 768
image_height: 576
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.1849793023942239e+03, 0., 3.2421165613567496e+02, 0.,
       1.1945826706005098e+03, 2.8257084629534870e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -1.5685706022732190e-01, 6.3090533769437546e-02, 0., 0., 0. ]
rvec: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1.6704946488143915e+00, -9.1526187231274014e-01,
       6.1546617970563389e-01 ]
tvec: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 8.2902576561883190e-01, -3.1756135260130685e+00,
       3.5469243976912516e+01 ]
