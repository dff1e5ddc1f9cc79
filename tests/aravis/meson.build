# Aravis fake-camera integration tests: the closed loop through aravissrc on
# the in-process fake camera (no network), and on the GigE Vision fake camera
# inside a private network namespace, through the README's and the examples'
# pipelines with the element's defaults (AE_ARAVIS_CONTROL_DELAY=N in the
# environment runs them with control-delay=N instead). aravissrc comes from
# the system plugin directory, which the test programs add to
# GST_PLUGIN_PATH_1_0 themselves (from GST_PLUGIN_SYSTEM_DIR in test_env),
# with a registry of their own.
if not aravis_dep.found()
  subdir_done()
endif

aravis_loop_lib = static_library('aravis_loop', 'aravis_loop.cpp',
  dependencies : [gst_dep, aravis_dep])
aravis_loop_dep = declare_dependency(link_with : aravis_loop_lib,
  dependencies : [gst_dep, aravis_dep] + sanitizer_deps)

# The plugin must be built before the tests load it.
aravis_test_deps = [gst_plugin]

# Under ASan these scan every system plugin in their own process, and GLib
# then leaks its first quark table on purpose (lsan.supp): the full malloc
# stacks, through GLib's frames, let the suppression see where it comes from.
aravis_env = test_env
if asan_options != ''
  aravis_env = environment(test_env_vars +
    {'ASAN_OPTIONS' : asan_options + ':fast_unwind_on_malloc=0'})
endif

test_aravis_fake_camera = executable('test_aravis_fake_camera',
  'test_aravis_fake_camera.cpp',
  dependencies : [aravis_loop_dep, gtest_dep])
test('test_aravis_fake_camera', test_aravis_fake_camera,
  env : aravis_env, suite : 'aravis', timeout : 180, is_parallel : false,
  depends : aravis_test_deps)

ae_gige_client = executable('ae_gige_client', 'ae_gige_client.cpp',
  dependencies : [aravis_loop_dep])
# Both GigE tests run their client through gige_namespace.sh: the fake camera
# and the client in a private network namespace of their own.
gige_script = find_program('gige_namespace.sh')
foreach start : ['1000', '1000000']
  test('test_gige_fake_camera_' + start, gige_script,
    args : ['90', ae_gige_client, start],
    env : aravis_env, suite : 'aravis', timeout : 150, is_parallel : false,
    depends : aravis_test_deps)
endforeach

# The camera stops answering: the GigE fake camera killed mid-stream.
ae_gige_fault_client = executable('ae_gige_fault_client', 'ae_gige_fault_client.cpp',
  dependencies : [aravis_loop_dep, thread_dep])
test('test_gige_camera_killed', gige_script,
  args : ['120', ae_gige_fault_client, '--camera-pid'], env : aravis_env, suite : ['faults', 'aravis'],
  timeout : 180, is_parallel : false, depends : aravis_test_deps)

# A rig of two GigE fake cameras on 127.0.0.1 and 127.0.0.2 (issue 20).
ae_gige_rig_client = executable('ae_gige_rig_client', 'ae_gige_rig_client.cpp',
  dependencies : [aravis_loop_dep])
test('test_gige_rig', gige_script,
  args : ['90', ae_gige_rig_client, '--two-cameras'], env : aravis_env, suite : 'aravis',
  timeout : 150, is_parallel : false, depends : aravis_test_deps)
