# SPDX-License-Identifier: LGPL-2.1-or-later
# Fuzz targets of every parser (fuzz_targets.cpp). With -Dfuzzing=true (clang), one libFuzzer
# executable per target, run by scripts/fuzz.sh; with the tests, a regression test that replays
# the seed corpora and every crasher found through the same targets.
fuzz_names = ['bvh', 'camera', 'tsai', 'model', 'scene', 'truth']
fuzz_cpp_args = ['-DLOCOMOTION_FUZZ_SOURCE_DIR="@0@"'.format(meson.project_source_root())]

fuzz_targets_lib = static_library('loco-fuzz-targets', 'fuzz_targets.cpp',
  cpp_args : fuzz_cpp_args,
  dependencies : locomotion_core_dep)

if get_option('fuzzing')
  foreach t : fuzz_names
    executable('fuzz-' + t, 'fuzz_main.cpp',
      cpp_args : ['-DLOCO_FUZZ_TARGET="@0@"'.format(t)],
      link_with : fuzz_targets_lib,
      link_args : ['-fsanitize=fuzzer'],
      dependencies : locomotion_core_dep)
  endforeach
endif

if get_option('tests').allowed() and gtest_main_dep.found()
  exe = executable('test-fuzz-regressions', 'test_fuzz_regressions.cpp',
    cpp_args : fuzz_cpp_args,
    link_with : fuzz_targets_lib,
    dependencies : [locomotion_core_dep, gtest_main_dep])
  test('fuzz-regressions', exe, env : test_env, protocol : 'gtest', suite : 'core',
    timeout : 300)
endif
