# libFuzzer targets (issue 6). With -Dfuzzing=true (clang) each is a libFuzzer
# binary fuzz_<name>; scripts/fuzz.sh runs them. In every build the saved
# corpus (corpus/<name>/: seeds, interesting finds and the inputs of fixed
# crashes) is replayed once as test 'fuzz_<name>' of suite 'fuzz': by the
# libFuzzer binary with -runs=0 here, by fuzz_<name>-replay (replay_main.cpp
# instead of libFuzzer) in a gcc build, so CI covers the corpus without clang.
fuzz_targets = {
  'detection_event' : {
    'sources' : files('fuzz_detection_event.cpp'),
    'deps' : [gst_dep, gstae_dep],
  },
  'detection_numbers' : {
    'sources' : files('fuzz_detection_numbers.cpp'),
    'deps' : [gst_dep, gstae_dep],
  },
  'parameters' : {
    'sources' : files('fuzz_parameters.cpp') + parameter_structure_src,
    'deps' : [gst_dep, core_dep],
  },
  'camera_response' : {
    'sources' : files('fuzz_camera_response.cpp'),
    'deps' : [core_dep],
  },
  'sim_scripts' : {
    'sources' : files('fuzz_sim_scripts.cpp'),
    'deps' : [core_dep],
  },
  'metrics' : {
    'sources' : files('fuzz_metrics.cpp'),
    'deps' : [core_dep],
  },
  'exposure_stack' : {
    'sources' : files('fuzz_exposure_stack.cpp'),
    'deps' : [core_dep],
  },
  'buffer_path' : {
    'sources' : files('fuzz_buffer_path.cpp') + image_view_src,
    'deps' : [gst_dep, gstvideo_dep, core_dep],
  },
  'detection_focus' : {
    'sources' : files('fuzz_detection_focus.cpp') + detection_store_src,
    'deps' : [gst_dep, gstvideo_dep, gstae_dep, core_dep],
  },
  'soft_percentile' : {
    'sources' : files('fuzz_soft_percentile.cpp'),
    'deps' : [core_dep],
  },
}

fuzz_inc = include_directories('.', '../../gst')
foreach name, t : fuzz_targets
  corpus = meson.current_source_dir() / 'corpus' / name
  if get_option('fuzzing')
    exe = executable('fuzz_' + name, t['sources'], include_directories : fuzz_inc,
      dependencies : t['deps'], link_args : ['-fsanitize=fuzzer'])
    args = ['-runs=0', corpus]
  else
    exe = executable('fuzz_' + name + '-replay', t['sources'], 'replay_main.cpp',
      include_directories : fuzz_inc, dependencies : t['deps'])
    args = [corpus]
  endif
  test('fuzz_' + name, exe, args : args, env : test_env_full_stacks, suite : 'fuzz',
    timeout : 30)
endforeach
