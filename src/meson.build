# The core library: C++17 on OpenCV and Eigen, no GStreamer.
# One line per module; keep the list sorted.
core_sources = files(
  'background.cpp',
  'bvh.cpp',
  'camera.cpp',
  'cycles.cpp',
  'flow.cpp',
  'hfsm.cpp',
  'model.cpp',
  'person_detector.cpp',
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
  'track_metrics.cpp',
  'tracker.cpp',
  'tracker_assignment.cpp',
  'tracker_kalman.cpp',
  'tsai.cpp',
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
