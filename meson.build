# SPDX-License-Identifier: LGPL-2.1-or-later
project('gst-locomotion', ['c', 'cpp'],
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0.0',
  default_options : [
    'warning_level=2',
    'cpp_std=c++17',
    'c_std=gnu11',
    'buildtype=debugoptimized',
  ])

gst_api_version = '1.0'
gst_req = '>= 1.22'

# Core (no GStreamer): OpenCV and Eigen.
opencv_dep = dependency('opencv4', version : '>= 4.5', include_type : 'system')
eigen_dep = dependency('eigen3', version : '>= 3.3', include_type : 'system')
json_dep = dependency('nlohmann_json', version : '>= 3.9')

# Plugin side.
gst_dep = dependency('gstreamer-1.0', version : gst_req)
gstbase_dep = dependency('gstreamer-base-1.0', version : gst_req)
gstvideo_dep = dependency('gstreamer-video-1.0', version : gst_req)
gstapp_dep = dependency('gstreamer-app-1.0', version : gst_req)
gstcheck_dep = dependency('gstreamer-check-1.0', version : gst_req, required : get_option('tests'))
gtest_dep = dependency('gtest', main : false, required : get_option('tests'))
gtest_main_dep = dependency('gtest', main : true, required : get_option('tests'))

libm_dep = meson.get_compiler('c').find_library('m', required : false)

plugins_install_dir = join_paths(get_option('libdir'), 'gstreamer-1.0')

cdata = configuration_data()
cdata.set_quoted('PACKAGE', 'gst-locomotion')
cdata.set_quoted('VERSION', meson.project_version())
cdata.set_quoted('PACKAGE_VERSION', meson.project_version())
cdata.set_quoted('GST_LICENSE', 'LGPL')
cdata.set_quoted('GST_PACKAGE_NAME', 'gst-locomotion')
cdata.set_quoted('GST_PACKAGE_ORIGIN', 'https://github.com/gst-locomotion/gst-locomotion')
cdata.set_quoted('LOCOMOTION_DATADIR',
  join_paths(get_option('prefix'), get_option('datadir'), 'gst-locomotion'))
# The default model where it lies in the source tree, for running from the build tree.
cdata.set_quoted('LOCOMOTION_SOURCE_DATADIR', join_paths(meson.project_source_root(), 'data'))
configure_file(output : 'config.h', configuration : cdata)
config_inc = include_directories('.')

if get_option('fuzzing')
  if meson.get_compiler('cpp').get_id() != 'clang'
    error('-Dfuzzing=true needs clang for libFuzzer: CC=clang CXX=clang++ meson setup ... ' +
      '(scripts/fuzz.sh does it)')
  endif
  # Coverage for libFuzzer in every object; only the fuzz targets link its main. Undefined
  # behaviour aborts, so the fuzzer sees it as a crash.
  add_project_arguments('-fsanitize=fuzzer-no-link', '-fno-sanitize-recover=all',
    language : ['c', 'cpp'])
endif

subdir('src')
install_data('data/locomotion-model.json',
  install_dir : join_paths(get_option('datadir'), 'gst-locomotion'))
# The CMU clips the default model and the scene generator's default people are made of.
install_subdir('data/mocap', install_dir : join_paths(get_option('datadir'), 'gst-locomotion'))
subdir('gst-libs/gst/locomotion')
subdir('gst')
subdir('tools')
if get_option('tests').allowed()
  subdir('tests')
endif
# The parsers' fuzz targets and their regression test (that one with the tests).
if get_option('tests').allowed() or get_option('fuzzing')
  subdir('tests/fuzz')
endif
if get_option('examples').allowed()
  subdir('examples')
endif
if get_option('bench').allowed()
  subdir('bench')
endif
