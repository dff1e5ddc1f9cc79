core_inc = include_directories('.')

install_headers(
  'autoexposure/image_view.h',
  'autoexposure/metering.h',
  'autoexposure/exposure_settings.h',
  'autoexposure/exposure_allocator.h',
  'autoexposure/delayed_settings.h',
  'autoexposure/parameters.h',
  'autoexposure/controller.h',
  'autoexposure/mean_controller.h',
  'autoexposure/target_quad.h',
  'autoexposure/target_mask.h',
  'autoexposure/detection_focus_controller.h',
  'autoexposure/bracket_search.h',
  'autoexposure/decision_memory.h',
  'autoexposure/gamma_controller.h',
  'autoexposure/camera_response.h',
  'autoexposure/gradient_ascent_controller.h',
  'autoexposure/nelder_mead.h',
  'autoexposure/noise_aware_controller.h',
  'autoexposure/text_excerpt.h',
  'autoexposure/rig.h',
  'autoexposure/rig_mosaic.h',
  subdir : 'autoexposure')
install_subdir('autoexposure/metrics', install_dir : get_option('includedir') / 'autoexposure')
install_subdir('autoexposure/sim', install_dir : get_option('includedir') / 'autoexposure')
install_headers('gst/autoexposure/frame-settings-meta.h', 'gst/autoexposure/detection-event.h',
  subdir : 'gstreamer-1.0/gst/autoexposure')
