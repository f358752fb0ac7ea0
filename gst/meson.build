# SPDX-License-Identifier: LGPL-2.1-or-later
# The plugin: one shared module, libgstlocomotion.so, registering every element.
plugin_sources = files(
  'gstbgsub.cpp',
  'gsthumantrack.cpp',
  'gstlococonvert.cpp',
  'gstlocoevents.cpp',
  'gstlocoframe.cpp',
  'gstlocogap.cpp',
  'gstlocomotiondecode.cpp',
  'gstlocopool.cpp',
  'gstmotionflow.cpp',
  'gstskeletonoverlay.cpp',
  'plugin.cpp',
)

gstlocomotion_plugin = shared_module('gstlocomotion', plugin_sources,
  # The plugin of the build tree may read the default model from the source tree; installed
  # ones only from the prefix.
  cpp_args : ['-DHAVE_CONFIG_H',
    '-DLOCOMOTION_BUILD_PLUGINDIR="@0@"'.format(meson.current_build_dir())],
  include_directories : [config_inc],
  dependencies : [locomotion_runtime_dep, gstlocomotion_meta_dep, gst_dep, gstbase_dep,
    gstvideo_dep],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : plugins_install_dir)

# `meson devenv -C build gst-inspect-1.0 locomotion` finds the plugin in the build tree.
plugin_devenv = environment()
plugin_devenv.prepend('GST_PLUGIN_PATH', meson.current_build_dir())
meson.add_devenv(plugin_devenv)
