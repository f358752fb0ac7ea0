# SPDX-License-Identifier: LGPL-2.1-or-later
# The core library: C++17 on OpenCV and Eigen, no GStreamer.
# One line per module; keep the list sorted.
# What the elements run: background model, detector and tracker, camera, flow, templates, model,
# decoder, outputs and drawing.
runtime_sources = files(
  'appearance.cpp',
  'background.cpp',
  'cadence.cpp',
  'in_place_motion.cpp',
  'bvh.cpp',
  'bvh_writer.cpp',
  'camera.cpp',
  'camera_file.cpp',
  'cycles.cpp',
  'decoded_json.cpp',
  'decoder.cpp',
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
  'track_json.cpp',
  'tracker.cpp',
  'tracker_assignment.cpp',
  'tracker_kalman.cpp',
  'tsai.cpp',
  'viterbi.cpp',
)

# What tools, tests and benchmarks add: the scene generator with its ground truth, and the
# metrics that score against it.
sim_sources = files(
  'decode_metrics.cpp',
  'synth_background.cpp',
  'synth_degrade.cpp',
  'synth_frame.cpp',
  'synth_motion.cpp',
  'synth_render.cpp',
  'synth_scene.cpp',
  'synth_truth.cpp',
  'synth_writer.cpp',
  'timeline_plot.cpp',
  'track_metrics.cpp',
)

core_deps = [opencv_dep, eigen_dep, json_dep]
core_inc = include_directories('../include')

# The plugin links the runtime only; tools, tests and benchmarks link both (locomotion_core_dep).
locomotion_runtime = static_library('locomotion-runtime', runtime_sources,
  include_directories : core_inc,
  dependencies : core_deps,
  pic : true,
  install : false)

locomotion_runtime_dep = declare_dependency(
  link_with : locomotion_runtime,
  include_directories : core_inc,
  dependencies : core_deps)

locomotion_sim = static_library('locomotion-sim', sim_sources,
  dependencies : locomotion_runtime_dep,
  pic : true,
  install : false)

locomotion_core_dep = declare_dependency(
  link_with : [locomotion_sim, locomotion_runtime],
  include_directories : core_inc,
  dependencies : core_deps)
