# SPDX-License-Identifier: LGPL-2.1-or-later
# Example applications, built against the installed C API of the metas.
loco_print = executable('loco-print', 'loco-print.c',
  dependencies : [gst_dep, gstapp_dep, gstlocomotion_meta_dep],
  install : false)

if get_option('tests').allowed()
  test('example-loco-print', find_program('../tests/examples/test-loco-print.sh'),
    args : [loco_print, locomotion_scene,
      join_paths(meson.project_source_root(), 'tests', 'scenes', 'crossing_small.json'),
      join_paths(meson.current_build_dir(), 'loco-print-out')],
    env : test_env, suite : 'examples', timeout : 300,
    depends : [gstlocomotion_plugin])
endif

# The same in Python, through GObject introspection of the metas' library.
if get_option('tests').allowed() and gir_dep.found()
  test('example-loco-print-py', find_program('../tests/examples/test-loco-print-py.sh'),
    args : [files('loco_print.py'), loco_print, locomotion_scene,
      join_paths(meson.project_source_root(), 'tests', 'scenes', 'crossing_small.json'),
      join_paths(meson.current_build_dir(), 'loco-print-py-out'),
      join_paths(meson.project_build_root(), 'gst-libs', 'gst', 'locomotion'),
      join_paths(meson.project_build_root(), 'gst-libs', 'gst', 'locomotion')],
    env : test_env, suite : 'examples', timeout : 300,
    depends : [gstlocomotion_plugin, gstlocomotion_gir])
endif
