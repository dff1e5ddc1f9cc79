# Faults and soak (issue 6, items 3 and 4): what a camera pipeline meets in
# the field — a source that ignores writes, is unlinked or replaced, caps and
# sizes that change, degenerate frames, state cycles, property storms — and
# a long run that must neither leak nor slow down.

faults_element_test = executable('test_faults_element', 'test_faults_element.cpp',
  '../gst/test_camera_object.c', include_directories : include_directories('../gst'),
  dependencies : [gstcheck_dep, gst_dep, gstvideo_dep, gtest_own_main_dep])
test('test_faults_element', faults_element_test, env : test_env_full_stacks, suite : 'faults',
  timeout : 240, depends : gst_plugin)

camera_lifecycle_test = executable('test_camera_lifecycle', 'test_camera_lifecycle.cpp',
  '../gst/test_camera_object.c', include_directories : include_directories('../gst'),
  dependencies : [gstcheck_dep, gst_dep, gtest_own_main_dep])
test('test_camera_lifecycle', camera_lifecycle_test, env : test_env_full_stacks,
  suite : 'faults', timeout : 120, depends : gst_plugin)

faults_pipeline_test = executable('test_faults_pipeline', 'test_faults_pipeline.cpp',
  dependencies : [gst_dep, gtest_own_main_dep, thread_dep])
test('test_faults_pipeline', faults_pipeline_test, env : test_env_full_stacks, suite : 'faults',
  timeout : 180, depends : gst_plugin)

# The soak program; scripts/soak.sh runs it for 100 000 frames, the test
# below for 2 000 with looser limits (the resident set after warm-up still
# under 1 MiB of growth).
# Not in sanitized builds: ASan's quarantine and shadow memory grow the
# resident set on their own.
if apriltag_dep.found()
  ae_soak = executable('ae_soak', 'ae_soak.cpp', dependencies : [gst_dep] + sanitizer_deps)
endif
if apriltag_dep.found() and sanitize == 'none'
  test('test_soak_short', ae_soak,
    args : ['--frames', '2000', '--width', '320', '--height', '240', '--max-drift', '2.0'],
    env : test_env, suite : 'faults', timeout : 240, depends : gst_plugin)
endif

# 200 NULL↔PLAYING cycles under valgrind memcheck: no leak, no invalid access.
# Valgrind cannot run a sanitized program; the sanitized builds have LSan.
ae_state_cycles = executable('ae_state_cycles', 'ae_state_cycles.cpp',
  dependencies : [gst_dep] + sanitizer_deps)
if sanitize == 'none'
  test('test_state_cycles_valgrind', find_program('test_state_cycles_valgrind.sh'),
    args : [ae_state_cycles, '200'], env : test_env, suite : 'faults', timeout : 300,
    depends : gst_plugin)
endif
