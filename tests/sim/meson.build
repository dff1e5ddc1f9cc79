# Tests of the simulated camera (camera model, scenes, hdrsimsrc).
sim_core_tests = [
  'test_sim_sensor_model',
  'test_sim_noise',
  'test_sim_scripts',
  'test_sim_scenes',
  'test_sim_frame_renderer',
  'test_exposure_stack',
  'test_sim_focus',
  'test_sim_cases',
  'test_setting_latency',
]

foreach name : sim_core_tests
  exe = executable(name, name + '.cpp', dependencies : [core_dep, gtest_dep])
  test(name, exe, env : test_env, suite : 'sim', timeout : 120)
endforeach

test_hdrsimsrc = executable('test_hdrsimsrc', 'test_hdrsimsrc.cpp',
  dependencies : [core_dep, gstae_dep, gst_dep, gstcheck_dep, gtest_dep])
test('test_hdrsimsrc', test_hdrsimsrc, env : test_env_full_stacks, suite : 'sim', timeout : 120,
  depends : gst_plugin)

# The simulator's AprilTag target, checked with the AprilTag library's detector.
if apriltag_dep.found()
  test_sim_target = executable('test_sim_target', 'test_sim_target.cpp',
    dependencies : [core_dep, tags_dep, gtest_dep])
  test('test_sim_target', test_sim_target, env : test_env, suite : 'sim', timeout : 120)
  test_tag_detector = executable('test_tag_detector', 'test_tag_detector.cpp',
    dependencies : [core_dep, tags_dep, gtest_dep])
  test('test_tag_detector', test_tag_detector, env : test_env, suite : 'sim', timeout : 120)
endif

# Render time of the simulator, for docs/performance.md (not a test).
executable('bench_sim_render', 'bench_sim_render.cpp', dependencies : [core_dep])
