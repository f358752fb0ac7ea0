# SPDX-License-Identifier: LGPL-2.1-or-later
# Element tests: GstHarness driven by GoogleTest, against the plugin built in gst/.
gst_test_utils = static_library('loco-test-utils', 'loco_test_utils.cpp',
  dependencies : [gstcheck_dep, gstvideo_dep, gstapp_dep, gstlocomotion_meta_dep,
    locomotion_core_dep])

gst_tests = [
  'bgsub',
  'concurrency',
  'crash_outputs',
  'decode_pipeline',
  'errors',
  'faults',
  'humantrack',
  'locomotiondecode',
  'metas',
  'motionflow',
  'pipeline',
  'skeletonoverlay',
]

foreach t : gst_tests
  exe = executable('test-gst-' + t, ['test_' + t + '.cpp', 'gst_test_main.cpp'],
    link_with : gst_test_utils,
    dependencies : [gstcheck_dep, gstvideo_dep, gstapp_dep, gstlocomotion_meta_dep,
      locomotion_core_dep, gtest_dep])
  test('gst-' + t, exe, env : test_env, protocol : 'gtest', suite : 'gst', timeout : 300,
    depends : gstlocomotion_plugin)
endforeach
