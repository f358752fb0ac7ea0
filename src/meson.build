# SPDX-License-Identifier: LGPL-2.1-or-later
# The core library: C++17 on OpenCV and Eigen, no GStreamer.
# One line per module; keep the list sorted.
core_sources = files(
  'appearance.cpp',
  'background.cpp',
  'bvh.cpp',
  'bvh_writer.cpp',
  'camera.cpp',
  'camera_file.cpp',
  'cycles.cpp',
  'decoded_json.cpp',
  'decoder.cpp',
  'decode_metrics.cpp',
  'flow.cpp',
  'hfsm.cpp',
  'model.cpp',
  'motion_template.cpp',
  'overlay.cpp',
  'overlay_canvas.cpp',
  'overlay_timeline.cpp',
  'overlay_view.cpp',
  'person_detector.cpp',
  'phase_fit.cpp',
  'skeleton.cpp',
  'speed_prior.cpp',
  'states.cpp',
  'synth_background.cpp',
  'synth_degrade.cpp',
  'synth_frame.cpp',
  'synth_motion.cpp',
  'synth_render.cpp',
  'synth_scene.cpp',
  'synth_truth.cpp',
  'synth_writer.cpp',
  'timeline_plot.cpp',
  'track_json.cpp',
  'track_metrics.cpp',
  'tracker.cpp',
  'tracker_assignment.cpp',
  'tracker_kalman.cpp',
  'tsai.cpp',
  'viterbi.cpp',
)

core_deps = [opencv_dep, eigen_dep, json_dep]
core_inc = include_directories('../include')

locomotion_core = static_library('locomotion-core', core_sources,
  include_directories : core_inc,
  dependencies : core_deps,
  pic : true,
  install : false)

locomotion_core_dep = declare_dependency(
  link_with : locomotion_core,
  include_directories : core_inc,
  dependencies : core_deps)
