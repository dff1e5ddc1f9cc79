core_sources = files(
  'image_view.cpp',
  'metering.cpp',
  'luma_rows.cpp',
  'exposure_settings.cpp',
  'exposure_allocator.cpp',
  'delayed_settings.cpp',
  'delay_estimator.cpp',
  'cycle_detector.cpp',
  'exposure_loop.cpp',
  'parameters.cpp',
  'controller.cpp',
  'controller_factory.cpp',
  'mean_controller.cpp',
  'target_mask.cpp',
  'detection_focus_controller.cpp',
  'bracket_search.cpp',
  'probe_sweep.cpp',
  'global_sweep.cpp',
  'decision_memory.cpp',
  'gamma_controller.cpp',
  'camera_response.cpp',
  'gradient_ascent_controller.cpp',
  'nelder_mead.cpp',
  'noise_aware_controller.cpp',
  'setting_grid.cpp',
  'probe_budget.cpp',
  'probe_schedule.cpp',
  'grid_search_controller.cpp',
  'sweep_controller.cpp',
  'particle_filter.cpp',
  'particle_filter_controller.cpp',
  'contrast_autofocus.cpp',
  'text_excerpt.cpp',
  'rig_mosaic.cpp',
  'rig.cpp',
  'file_kind.cpp',
)

# The float metric loops want FMA contraction and the vectoriser at any -O
# level (see vector_clones.h).
metrics_lib = static_library('ae_metrics',
  'metrics/working_image.cpp',
  'metrics/gradient_information.cpp',
  'metrics/soft_percentile.cpp',
  'metrics/image_entropy.cpp',
  'metrics/noise_estimate.cpp',
  'metrics/sobel_entropy.cpp',
  'metrics/reference_kernels.cpp',
  include_directories : core_inc,
  cpp_args : cxx.get_supported_arguments(['-ffp-contract=fast', '-fvect-cost-model=dynamic']),
  dependencies : [opencv_dep],
  pic : true)

# The simulated camera's model and scenes (defines sim_sources).
subdir('sim')

core_lib = static_library('autoexposure', core_sources + sim_sources,
  link_whole : metrics_lib,
  include_directories : core_inc,
  dependencies : [opencv_dep, thread_dep],
  pic : true,
  install : true)

core_dep = declare_dependency(link_with : core_lib,
  include_directories : core_inc,
  dependencies : [opencv_dep, thread_dep])

subdir('tags')

pkg = import('pkgconfig')
pkg.generate(core_lib,
  name : 'autoexposure',
  description : 'Exposure, gain and focus control for robot cameras (core library)')
