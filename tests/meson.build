# SPDX-License-Identifier: LGPL-2.1-or-later
# Unit tests of the core (GoogleTest), element tests (GstHarness + GoogleTest) and pipeline tests.
shared_dir = join_paths(meson.project_source_root(), '..', 'shared')

test_env = environment()
test_env.set('LOCOMOTION_SHARED_DIR', shared_dir)
test_env.set('LOCOMOTION_SOURCE_DIR', meson.project_source_root())
# Clips: the shipped CMU ones; the scene loader then tries $LOCOMOTION_SHARED_DIR/mocap, the
# development data beside the checkout (Xia, SFU), where it is there.
test_env.set('LOCOMOTION_MOCAP_PATH', join_paths(meson.project_source_root(), 'data', 'mocap'))
test_env.set('LOCOMOTION_BUILD_DIR', meson.project_build_root())
test_env.set('GST_PLUGIN_PATH', join_paths(meson.project_build_root(), 'gst'))
test_env.set('GST_REGISTRY', join_paths(meson.project_build_root(), 'tests', 'registry.bin'))
test_env.set('GST_DEBUG', '*:2')

# Core unit tests: one executable per module; keep the list sorted.
core_tests = [
  'appearance',
  'background',
  'bvh',
  'bvh_writer',
  'cadence',
  'camera',
  'flow',
  'cycles',
  'decode_metrics',
  'decoder',
  'hfsm',
  'in_place_motion',
  'model',
  'motion_template',
  'overlay',
  'person_detector',
  'phase_fit',
  'speed_prior',
  'states',
  'synth',
  'timeline',
  'track_metrics',
  'tracker',
  'tracker_assignment',
  'tracker_kalman',
  'tsai',
  'viterbi',
]

foreach t : core_tests
  exe = executable('test-core-' + t, join_paths('core', 'test_' + t + '.cpp'),
    dependencies : [locomotion_core_dep, gtest_main_dep])
  test('core-' + t, exe, env : test_env, protocol : 'gtest', suite : 'core', timeout : 300)
endforeach

subdir('gst')

# Docs that run: every gst-launch-1.0 line of README.md and of the elements' doc comments, on
# the first seconds of vtest.avi and a small rendered scene.
test('docs-launch-lines', find_program('docs/test-launch-lines.py'),
  args : [meson.project_source_root(), locomotion_scene,
    join_paths(meson.current_build_dir(), 'launch-lines-out')],
  env : test_env, suite : 'docs', timeout : 600, depends : [gstlocomotion_plugin])

# Installs like a plugin: meson install --destdir, then gst-inspect-1.0, pkg-config and
# examples/loco-print.c against the installed files only.
test('install', find_program('install/test-install.sh'),
  args : [meson.project_build_root(), meson.project_source_root(), get_option('prefix'),
    get_option('libdir'), get_option('datadir'),
    join_paths(meson.project_source_root(), 'tests', 'scenes', 'crossing_small.json'),
    join_paths(meson.current_build_dir(), 'install-out')],
  env : test_env, suite : 'install', timeout : 600,
  depends : [gstlocomotion_plugin, gstlocomotion_meta, locomotion_scene])

# scripts/batch.sh: three short videos, two at a time, resumable.
test('batch', find_program('batch/test-batch.sh'),
  args : [meson.project_source_root(), locomotion_scene,
    join_paths(meson.current_build_dir(), 'batch-out')],
  env : test_env, suite : 'batch', timeout : 600, depends : [gstlocomotion_plugin])
