# Public helpers other elements and applications link against: the
# frame-settings meta and the detections event.
gstae_lib = shared_library('gstautoexposure-1.0',
  'frame-settings-meta.c',
  'detection-event.c',
  c_args : ['-DBUILDING_GST_AUTOEXPOSURE'],
  include_directories : core_inc,
  dependencies : [gst_dep],
  version : meson.project_version(),
  install : true)
gstae_dep = declare_dependency(link_with : gstae_lib,
  include_directories : core_inc,
  dependencies : [gst_dep])

pkg.generate(gstae_lib,
  name : 'gstreamer-autoexposure-1.0',
  description : 'Frame-settings meta and detection event of the autoexposure plugin',
  subdirs : ['gstreamer-1.0'],
  requires : ['gstreamer-1.0'])

plugin_cpp_args = ['-DPACKAGE="autoexposure"', '-DVERSION="@0@"'.format(meson.project_version())]
if aravis_dep.found()
  plugin_cpp_args += ['-DHAVE_ARAVIS=1']
endif
if apriltag_dep.found()
  plugin_cpp_args += ['-DHAVE_APRILTAG=1']
endif

# The `parameters` structure reader, the frame-layout checks and the
# detections store, also built into their fuzz targets (tests/fuzz).
parameter_structure_src = files('parameter_structure.cpp')
image_view_src = files('image_view_from_buffer.cpp')
detection_store_src = files('detection_store.cpp')
plugin_sources = files('plugin.cpp', 'gstautoexposure.cpp', 'source_actuator.cpp', 'v4l2_controls.cpp',
  'gsthdrsimsrc.cpp', 'settings_warnings.cpp', 'enum_type.cpp', 'rig_membership.cpp')
plugin_sources += parameter_structure_src + image_view_src + detection_store_src
if apriltag_dep.found()
  plugin_sources += files('gstapriltag.cpp')
endif

# libgstautoexposure-1.0.so.0 from LIBDIR: relative when the plugin is in
# LIBDIR/gstreamer-1.0 (relocatable), else by its absolute path.
prefix = get_option('prefix')
plugin_install_rpath = prefix / get_option('libdir')
if prefix / plugins_install_dir == prefix / get_option('libdir') / 'gstreamer-1.0'
  plugin_install_rpath = '$ORIGIN/..'
endif

gst_plugin = library('gstautoexposure',
  plugin_sources,
  cpp_args : plugin_cpp_args,
  dependencies : [core_dep, gstae_dep, gst_dep, gstbase_dep, gstvideo_dep, aravis_dep,
    tags_dep, apriltag_dep],
  install : true,
  install_dir : plugins_install_dir,
  install_rpath : plugin_install_rpath)
