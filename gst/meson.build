# SPDX-License-Identifier: LGPL-2.1-or-later
# The plugin: one shared module, libgstlocomotion.so, registering every element.
plugin_sources = files(
  'gstbgsub.cpp',
  'gsthumantrack.cpp',
  'gstlococonvert.cpp',
  'gstlocoevents.cpp',
  'gstlocoframe.cpp',
  'gstlocomotiondecode.cpp',
  'gstlocopool.cpp',
  'gstmotionflow.cpp',
  'gstskeletonoverlay.cpp',
  'plugin.cpp',
)

gstlocomotion_plugin = shared_module('gstlocomotion', plugin_sources,
  cpp_args : ['-DHAVE_CONFIG_H'],
  include_directories : [config_inc],
  dependencies : [locomotion_core_dep, gstlocomotion_meta_dep, gst_dep, gstbase_dep,
    gstvideo_dep],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : plugins_install_dir)

# `meson devenv -C build gst-inspect-1.0 locomotion` finds the plugin in the build tree.
plugin_devenv = environment()
plugin_devenv.prepend('GST_PLUGIN_PATH', meson.current_build_dir())
meson.add_devenv(plugin_devenv)
