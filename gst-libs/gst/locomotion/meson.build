# SPDX-License-Identifier: LGPL-2.1-or-later
# The public C API of the metas: installed with a pkg-config file so applications can read them.
loco_meta_sources = files(
  'gstlocoflowmeta.c',
  'gstlocomaskmeta.c',
  'gstlocometa-private.c',
  'gstlocoskeleton.c',
  'gstlocostatemeta.c',
  'gstlocotrackmeta.c',
  'locomotion.c',
)
loco_meta_headers = files(
  'gstlocoflowmeta.h',
  'gstlocomaskmeta.h',
  'gstlocoskeleton.h',
  'gstlocostatemeta.h',
  'gstlocotrackmeta.h',
  'locomotion-prelude.h',
  'locomotion.h',
)

gst_libs_inc = include_directories('../..')

gstlocomotion_meta = library('gstlocomotion-' + gst_api_version, loco_meta_sources,
  c_args : ['-DBUILDING_GST_LOCOMOTION', '-DG_LOG_DOMAIN="GStreamer-Locomotion"'],
  include_directories : [gst_libs_inc],
  dependencies : [gst_dep, gstvideo_dep, libm_dep],
  version : '0.1.0',
  soversion : '0',
  gnu_symbol_visibility : 'hidden',
  install : true)

install_headers(loco_meta_headers, subdir : 'gstreamer-' + gst_api_version + '/gst/locomotion')

pkg = import('pkgconfig')
pkg.generate(gstlocomotion_meta,
  name : 'gstreamer-locomotion-' + gst_api_version,
  filebase : 'gstreamer-locomotion-' + gst_api_version,
  description : 'Metadata of gst-locomotion: foreground masks, tracks, flow, decoded gait states',
  subdirs : ['gstreamer-' + gst_api_version],
  requires : ['gstreamer-' + gst_api_version, 'gstreamer-video-' + gst_api_version])

gstlocomotion_meta_dep = declare_dependency(
  link_with : gstlocomotion_meta,
  include_directories : [gst_libs_inc],
  dependencies : [gst_dep, gstvideo_dep])
meson.override_dependency('gstreamer-locomotion-' + gst_api_version, gstlocomotion_meta_dep)

# GObject introspection (GstLocomotion-1.0.gir and .typelib), so that Python and other bindings
# read the tracks and states: `from gi.repository import GstLocomotion`.
gir_dep = dependency('gobject-introspection-1.0', required : get_option('introspection'))
if gir_dep.found()
  gnome = import('gnome')
  gstlocomotion_gir = gnome.generate_gir(gstlocomotion_meta,
    sources : loco_meta_headers + files('gstlocoflowmeta.c', 'gstlocomaskmeta.c',
      'gstlocoskeleton.c', 'gstlocostatemeta.c', 'gstlocotrackmeta.c', 'locomotion.c'),
    namespace : 'GstLocomotion',
    nsversion : gst_api_version,
    identifier_prefix : 'GstLoco',
    symbol_prefix : ['gst_loco', 'gst'],
    export_packages : 'gstreamer-locomotion-' + gst_api_version,
    includes : ['Gst-' + gst_api_version],
    header : 'gst/locomotion/locomotion.h',
    include_directories : [gst_libs_inc],
    dependencies : [gst_dep, gstvideo_dep],
    # The meta API types need GStreamer initialised when the scanner queries them.
    extra_args : ['--quiet', '--warn-all', '--add-init-section=extern void gst_init(gint*,gchar**);' +
      'g_setenv("GST_REGISTRY_DISABLE", "yes", TRUE);' + 'gst_init(NULL,NULL);'],
    install : true)
endif
