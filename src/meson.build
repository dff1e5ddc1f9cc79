core_sources = files(
  'image_view.cpp',
  'metering.cpp',
  'exposure_settings.cpp',
  'exposure_allocator.cpp',
  'delayed_settings.cpp',
  'parameters.cpp',
  'controller.cpp',
  'mean_controller.cpp',
)

# The simulated camera's model and scenes (defines sim_sources).
subdir('sim')

core_lib = static_library('autoexposure', core_sources + sim_sources,
  include_directories : core_inc,
  dependencies : [opencv_dep, thread_dep],
  pic : true,
  install : true)

core_dep = declare_dependency(link_with : core_lib,
  include_directories : core_inc,
  dependencies : [opencv_dep, thread_dep])

pkg = import('pkgconfig')
pkg.generate(core_lib,
  name : 'autoexposure',
  description : 'Exposure, gain and focus control for robot cameras (core library)')
