gtest_main_dep = dependency('gtest', main : true)
gtest_nomain_dep = dependency('gtest')

# Sanitized builds (docs/reliability.md). Every test program of a thread
# build links the GLib lock annotations, which TSan needs to see GMutex,
# and runs OpenCV's loops on one thread.
sanitizer_deps = []
if sanitize == 'thread'
  tsan_sync = static_library('tsan_glib_sync', 'sanitizers/tsan_glib_sync.c',
    'sanitizers/tsan_opencv_serial.cpp', dependencies : [dependency('glib-2.0'), opencv_dep])
  sanitizer_deps += declare_dependency(link_whole : tsan_sync, link_args : ['-ldl'])
endif
gtest_dep = declare_dependency(dependencies : [gtest_main_dep] + sanitizer_deps)
gtest_own_main_dep = declare_dependency(dependencies : [gtest_nomain_dep] + sanitizer_deps)

# An isolated registry: only this build's plugin, unless a test adds the
# system plugin directory itself (aravissrc tests).
test_env_vars = {
  'GST_PLUGIN_SYSTEM_PATH_1_0' : '',
  'GST_PLUGIN_PATH_1_0' : meson.project_build_root() / 'gst',
  'GST_REGISTRY_1_0' : meson.current_build_dir() / 'registry.bin',
  'GST_PLUGIN_SYSTEM_DIR' : gst_dep.get_variable('pluginsdir'),
  'AE_SHARED_DATA' : meson.project_source_root() / '..' / 'shared' / 'data',
  'OPENCV_IO_ENABLE_OPENEXR' : '1',
  'GST_DEBUG' : '*:1',
}

asan_options = ''
if sanitize != 'none'
  supp = meson.current_source_dir() / 'sanitizers'
  # Any report fails the test: stop at the first one with a non-zero exit.
  asan_options = 'halt_on_error=1:abort_on_error=0:exitcode=86:detect_leaks=1:' + \
    'strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=0'
  test_env_vars += {
    # The plugin scanner is a separate program, not instrumented, that
    # cannot load a sanitized plugin: scan in the test's own process.
    'GST_REGISTRY_FORK' : 'no',
    # Plain malloc for every GLib allocation, pointers cleared on free, so
    # the sanitizers see each block (GLib 2.74 still has its slice allocator).
    'G_SLICE' : 'always-malloc',
    'G_DEBUG' : 'gc-friendly',
    'ASAN_OPTIONS' : asan_options,
    'LSAN_OPTIONS' : 'suppressions=' + supp / 'lsan.supp' + ':print_suppressions=0',
    'UBSAN_OPTIONS' : 'halt_on_error=1:print_stacktrace=1:exitcode=87',
    'TSAN_OPTIONS' : 'halt_on_error=1:exitcode=88:second_deadlock_stack=1:' + \
      'suppressions=' + supp / 'tsan.supp' + ':print_suppressions=0',
  }
endif
test_env = environment(test_env_vars)

core_tests = {
  'test_image_view' : files('core/test_image_view.cpp'),
  'test_metering' : files('core/test_metering.cpp'),
  'test_exposure_allocator' : files('core/test_exposure_allocator.cpp'),
  'test_delayed_settings' : files('core/test_delayed_settings.cpp'),
  'test_parameters' : files('core/test_parameters.cpp'),
  'test_mean_controller' : files('core/test_mean_controller.cpp'),
  'test_gamma_controller' : files('core/test_gamma_controller.cpp'),
  'test_camera_response' : files('core/test_camera_response.cpp'),
  'test_gradient_ascent_controller' : files('core/test_gradient_ascent_controller.cpp'),
  'test_nelder_mead' : files('core/test_nelder_mead.cpp'),
  'test_noise_aware_controller' : files('core/test_noise_aware_controller.cpp'),
  'test_working_image' : files('metrics/test_working_image.cpp'),
  'test_gradient_information' : files('metrics/test_gradient_information.cpp'),
  'test_soft_percentile' : files('metrics/test_soft_percentile.cpp'),
  'test_image_entropy' : files('metrics/test_image_entropy.cpp'),
  'test_noise_estimate' : files('metrics/test_noise_estimate.cpp'),
}

foreach name, src : core_tests
  exe = executable(name, src, dependencies : [core_dep, gtest_dep])
  test(name, exe, env : test_env, suite : 'core', timeout : 120)
endforeach

subdir('sim')
subdir('aravis')

element_test = executable('test_autoexposure_element',
  'gst/test_autoexposure_element.cpp', 'gst/test_camera_object.c',
  dependencies : [gstcheck_dep, gst_dep, gstae_dep, gtest_own_main_dep])
test('test_autoexposure_element', element_test, env : test_env, suite : 'gst',
  timeout : 120, depends : gst_plugin)

closed_loop_test = executable('test_closed_loop', 'closedloop/test_closed_loop.cpp',
  dependencies : [gstcheck_dep, gst_dep, gtest_own_main_dep])
test('test_closed_loop', closed_loop_test, env : test_env, suite : 'closedloop',
  timeout : 600, depends : gst_plugin)

gradient_closed_loop_test = executable('test_gradient_closed_loop',
  'closedloop/test_gradient_closed_loop.cpp', dependencies : [core_dep, gtest_dep])
test('test_gradient_closed_loop', gradient_closed_loop_test, env : test_env,
  suite : 'closedloop', timeout : 600)
