# SPDX-License-Identifier: LGPL-2.1-or-later
# Command-line tools.
executable('locomotion-model', 'locomotion-model.cpp',
  dependencies : [locomotion_core_dep],
  install : true)

locomotion_scene = executable('locomotion-scene', 'locomotion-scene.cpp',
  include_directories : config_inc,
  dependencies : [locomotion_core_dep],
  install : true)

executable('locomotion-timeline', 'locomotion-timeline.cpp',
  dependencies : [locomotion_core_dep],
  install : true)
