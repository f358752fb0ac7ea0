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
  'skeleton.cpp',
  'speed_prior.cpp',
  'states.cpp',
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
