# Command-line tools.
executable('locomotion-model', 'locomotion-model.cpp',
  dependencies : [locomotion_core_dep],
  install : true)

executable('locomotion-scene', 'locomotion-scene.cpp',
  dependencies : [locomotion_core_dep],
  install : true)
