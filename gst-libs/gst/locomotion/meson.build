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
