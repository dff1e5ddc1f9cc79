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

# Full malloc stacks, through GLib's frames (no frame pointers), so that
# lsan.supp can match where a block comes from: for every test that calls
# gst_init() with the registry — whichever of them finds it new scans the
# system plugins in process and outgrows GLib's quark table, which GLib leaks
# on purpose (in a fresh build such as CI's, not where the registry exists) —
# and for the fuzz replays (GStreamer's own structure-parser leak).
test_env_full_stacks = test_env
if sanitize != 'none'
  test_env_full_stacks = environment(test_env_vars + {
    'ASAN_OPTIONS' : asan_options + ':fast_unwind_on_malloc=0',
  })
endif

core_tests = {
  'test_image_view' : files('core/test_image_view.cpp'),
  'test_metering' : files('core/test_metering.cpp'),
  'test_exposure_allocator' : files('core/test_exposure_allocator.cpp'),
  'test_delayed_settings' : files('core/test_delayed_settings.cpp'),
  'test_exposure_loop' : files('core/test_exposure_loop.cpp'),
  'test_parameters' : files('core/test_parameters.cpp'),
  'test_mean_controller' : files('core/test_mean_controller.cpp'),
  'test_global_sweep' : files('core/test_global_sweep.cpp'),
  'test_gamma_controller' : files('core/test_gamma_controller.cpp'),
  'test_camera_response' : files('core/test_camera_response.cpp'),
  'test_gradient_ascent_controller' : files('core/test_gradient_ascent_controller.cpp'),
  'test_nelder_mead' : files('core/test_nelder_mead.cpp'),
  'test_noise_aware_controller' : files('core/test_noise_aware_controller.cpp'),
  'test_detection_focus_controller' : files('core/test_detection_focus_controller.cpp'),
  'test_working_image' : files('metrics/test_working_image.cpp'),
  'test_gradient_information' : files('metrics/test_gradient_information.cpp'),
  'test_soft_percentile' : files('metrics/test_soft_percentile.cpp'),
  'test_image_entropy' : files('metrics/test_image_entropy.cpp'),
  'test_noise_estimate' : files('metrics/test_noise_estimate.cpp'),
  'test_sobel_entropy' : files('metrics/test_sobel_entropy.cpp'),
  'test_particle_filter' : files('core/test_particle_filter.cpp'),
  'test_setting_grid' : files('core/test_setting_grid.cpp'),
  'test_grid_search_controllers' : files('core/test_grid_search_controllers.cpp'),
  'test_probe_budget' : files('core/test_probe_budget.cpp'),
  'test_contrast_autofocus' : files('core/test_contrast_autofocus.cpp'),
  'test_rig' : files('core/test_rig.cpp'),
}

foreach name, src : core_tests
  exe = executable(name, src, dependencies : [core_dep, gtest_dep])
  # The probe-budget runs are thousands of closed-loop frames: minutes under ASan.
  test(name, exe, env : test_env, suite : 'core', timeout : name == 'test_probe_budget' ? 600 : 120)
endforeach

# No heap allocation per frame (issue 18): the program replaces malloc,
# which the sanitizers replace themselves.
if sanitize == 'none'
  no_allocation_test = executable('test_no_allocation', 'core/test_no_allocation.cpp',
    dependencies : [core_dep, gtest_own_main_dep])
  test('test_no_allocation', no_allocation_test, env : test_env, suite : 'core', timeout : 300)
endif

subdir('sim')
subdir('aravis')
subdir('faults')

gstcontroller_dep = dependency('gstreamer-controller-1.0', version : gst_req)
element_test = executable('test_autoexposure_element',
  'gst/test_autoexposure_element.cpp', 'gst/test_camera_object.c',
  dependencies : [gstcheck_dep, gst_dep, gstae_dep, gstcontroller_dep, gtest_own_main_dep])
test('test_autoexposure_element', element_test, env : test_env_full_stacks, suite : 'gst',
  timeout : 120, depends : gst_plugin)

# No heap allocation per frame in transform_ip (issue 18); replaces malloc,
# which the sanitizers replace themselves.
if sanitize == 'none'
  element_no_allocation_test = executable('test_element_no_allocation',
    'gst/test_element_no_allocation.cpp', 'gst/test_camera_object.c',
    dependencies : [gstcheck_dep, gst_dep, gtest_own_main_dep])
  test('test_element_no_allocation', element_no_allocation_test, env : test_env, suite : 'gst',
    timeout : 120, depends : gst_plugin)
endif

focus_element_test = executable('test_autoexposure_focus',
  'gst/test_autoexposure_focus.cpp',
  dependencies : [gstcheck_dep, gst_dep, gstae_dep, gtest_own_main_dep])
test('test_autoexposure_focus', focus_element_test, env : test_env_full_stacks, suite : 'gst',
  timeout : 300, depends : gst_plugin)

detection_event_test = executable('test_detection_event',
  'gst/test_detection_event.cpp', dependencies : [gst_dep, gstae_dep, gtest_dep])
test('test_detection_event', detection_event_test, env : test_env_full_stacks, suite : 'gst', timeout : 60)

detections_test = executable('test_autoexposure_detections',
  'gst/test_autoexposure_detections.cpp', 'gst/test_camera_object.c',
  dependencies : [gstcheck_dep, gst_dep, gstvideo_dep, gstae_dep, dependency('gtest')])
test('test_autoexposure_detections', detections_test, env : test_env_full_stacks, suite : 'gst',
  timeout : 120, depends : gst_plugin)

# Video metas that do not fit their memory, into every element that maps frames.
buffer_layouts_test = executable('test_buffer_layouts', 'gst/test_buffer_layouts.cpp',
  dependencies : [gstcheck_dep, gst_dep, gstvideo_dep, dependency('gtest')])
test('test_buffer_layouts', buffer_layouts_test, env : test_env_full_stacks, suite : 'gst',
  timeout : 120, depends : gst_plugin)

# A rig's faults through the element: renegotiation, NULL, unlinking, a group
# changed while PLAYING (issue 20).
rig_faults_test = executable('test_rig_faults', 'gst/test_rig_faults.cpp',
  dependencies : [gst_dep, gstae_dep, gtest_own_main_dep])
test('test_rig_faults', rig_faults_test, env : test_env, suite : ['gst', 'faults'],
  timeout : 300, depends : gst_plugin)

closed_loop_test = executable('test_closed_loop', 'closedloop/test_closed_loop.cpp',
  dependencies : [gstcheck_dep, gst_dep, gtest_own_main_dep])
test('test_closed_loop', closed_loop_test, env : test_env, suite : 'closedloop',
  timeout : 600, depends : gst_plugin)

# A slice of test_loop_matrix through the element: hdrsimsrc lagging, not
# reporting, racing ahead, with autoexposure's defaults.
element_lagging_test = executable('test_element_lagging_camera',
  'closedloop/test_element_lagging_camera.cpp',
  dependencies : [gstcheck_dep, gst_dep, gtest_own_main_dep])
test('test_element_lagging_camera', element_lagging_test, env : test_env, suite : 'closedloop',
  timeout : 600, depends : gst_plugin)

# Two hdrsimsrc cameras in one group (a rig) on the two halves of one scene.
rig_closed_loop_test = executable('test_rig_closed_loop', 'closedloop/test_rig_closed_loop.cpp',
  dependencies : [core_dep, gst_dep, gstae_dep, gtest_own_main_dep])
test('test_rig_closed_loop', rig_closed_loop_test, env : test_env, suite : 'closedloop',
  timeout : 600, depends : gst_plugin)

gradient_closed_loop_test = executable('test_gradient_closed_loop',
  'closedloop/test_gradient_closed_loop.cpp', dependencies : [core_dep, gtest_dep])
test('test_gradient_closed_loop', gradient_closed_loop_test, env : test_env,
  suite : 'closedloop', timeout : 600)

# Every method against cameras that lag and do not report their settings
# (the core loop, ExposureLoop, as users run it).
loop_matrix_test = executable('test_loop_matrix', 'closedloop/test_loop_matrix.cpp',
  dependencies : [core_dep, gtest_dep])
test('test_loop_matrix', loop_matrix_test, env : test_env, suite : 'closedloop',
  timeout : 900)

# ae-bench end to end (tools/ae-bench.cpp): its CSV, determinism, bad arguments,
# the KLT columns under pan motion, --report with and without gnuplot.
if get_option('tools') and opencv_bench_found and apriltag_dep.found()
  ae_bench_test = executable('test_ae_bench', 'tools/test_ae_bench.cpp',
    dependencies : [opencv_dep, dependency('gtest')])
  test('test_ae_bench', ae_bench_test,
    args : [ae_bench.full_path(), ae_make_stack.full_path()], env : test_env,
    suite : 'tools', timeout : 300, depends : [ae_bench, ae_make_stack])
  # The report's bar-chart helper (tools/bench/report.h).
  bench_report_test = executable('test_bench_report', 'tools/test_bench_report.cpp',
    include_directories : include_directories('../tools'),
    link_with : bench_lib,
    dependencies : [core_dep, opencv_bench_dep, gtest_dep])
  test('test_bench_report', bench_report_test, suite : 'tools')
  # ae-bench --task-measures on two real scenes, every method's figures pinned (issue 17).
  task_measures_test = executable('test_task_measures', 'tools/test_task_measures.cpp',
    include_directories : include_directories('../tools'),
    link_with : bench_lib,
    dependencies : [core_dep, tags_dep, opencv_bench_dep, gtest_dep])
  test('test_task_measures', task_measures_test, env : test_env, suite : 'tools', timeout : 180)
endif

# The closed loop's scene clock, focus requests and decisions (Table I's cost columns).
closed_loop_decisions_test = executable('test_closed_loop_decisions',
  'tools/test_closed_loop_decisions.cpp', dependencies : [core_dep, gtest_dep])
test('test_closed_loop_decisions', closed_loop_decisions_test, env : test_env, suite : 'tools',
  timeout : 60)

# Paper 000's line evaluation: Canny + the Standard Hough Transform with 5×5 peaks,
# against cv::HoughLines and synthetic frames with known edges.
if get_option('tools') and opencv_bench_found and apriltag_dep.found()
  line_measure_test = executable('test_line_measure', 'tools/test_line_measure.cpp',
    include_directories : include_directories('../tools'),
    link_with : bench_lib,
    dependencies : [core_dep, opencv_bench_dep, gtest_dep])
  test('test_line_measure', line_measure_test, env : test_env, suite : 'tools', timeout : 120)

  # Issue 5's criteria on paper 000's six cases: the particle filter against the sweep.
  pf_closed_loop_test = executable('test_particle_filter_closed_loop',
    'closedloop/test_particle_filter_closed_loop.cpp',
    include_directories : include_directories('../tools'),
    link_with : bench_lib,
    dependencies : [core_dep, opencv_bench_dep, gtest_dep])
  test('test_particle_filter_closed_loop', pf_closed_loop_test, env : test_env,
    suite : 'closedloop', timeout : 600)
endif

# The thesis' drone experiment on the simulator: AprilTag detections fed back (issue 4).
if apriltag_dep.found()
  detection_closed_loop_test = executable('test_detection_closed_loop',
    'closedloop/test_detection_closed_loop.cpp', dependencies : [core_dep, tags_dep, gtest_dep])
  test('test_detection_closed_loop', detection_closed_loop_test, env : test_env,
    suite : 'closedloop', timeout : 600)
endif

# The apriltag element on real photos with ground truth, and with autoexposure.
if apriltag_dep.found()
  apriltag_test = executable('test_apriltag_element', 'gst/test_apriltag_element.cpp',
    dependencies : [gstcheck_dep, gst_dep, gstvideo_dep, gstae_dep, opencv_dep,
      dependency('gtest')])
  test('test_apriltag_element', apriltag_test, env : test_env_full_stacks, suite : 'gst',
    timeout : 300, depends : gst_plugin)
endif

# examples/embed.py: the autoexposure message's fields, apriltag's detections.
# Plain builds only: a sanitized plugin does not load into python3.
if get_option('examples') and apriltag_dep.found() and sanitize == 'none'
  test('test_embed_py', find_program('examples/test_embed_py.py'),
    args : [meson.project_source_root() / 'examples' / 'embed.py'],
    # fakesink and queue too, in a registry of its own.
    env : environment(test_env_vars + {
      'GST_PLUGIN_SYSTEM_PATH_1_0' : gst_dep.get_variable('pluginsdir'),
      'GST_REGISTRY_1_0' : meson.current_build_dir() / 'registry-examples.bin',
    }),
    suite : 'examples', timeout : 120, depends : gst_plugin)
endif

# scripts/demo.sh's pipeline, summary, plot and still at a small size, so the
# demo cannot rot (scripts/demo-compare.sh). Plain builds only: ae-record is a
# tool, and the system's compositor, textoverlay, jpegenc and avimux are
# needed, in a registry of its own.
if get_option('tools') and apriltag_dep.found() and sanitize == 'none'
  test('test_demo_pipeline', find_program('tools/test_demo_pipeline.sh'),
    args : [meson.project_source_root(), ae_record.full_path()],
    env : environment(test_env_vars + {
      'GST_PLUGIN_SYSTEM_PATH_1_0' : gst_dep.get_variable('pluginsdir'),
      'GST_REGISTRY_1_0' : meson.current_build_dir() / 'registry-demo.bin',
    }),
    suite : 'tools', timeout : 120, depends : [gst_plugin, ae_record])
endif

# meson install honours --prefix: a lean second build of this source tree
# installed into a temporary prefix and loaded from there (issue 19). Only
# in plain builds: it configures its own, so sanitizer runs would repeat it.
# Alone (is_parallel false): its build would slow the tests that time frames.
if sanitize == 'none' and not get_option('fuzzing')
  test('test_prefix_install', find_program('install/prefix_install.sh'),
    args : [meson.project_source_root()], suite : 'install', timeout : 900,
    is_parallel : false)
endif

# Fuzz targets (issue 6): their saved corpus replayed, also in builds without clang.
subdir('fuzz')
