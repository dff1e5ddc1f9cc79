# Command-line tools and benchmarks.

# ae-perf: per-frame cost of meter() and of the whole element (docs/performance.md).
benchmark_dep = dependency('benchmark', required : false)
# gstcheck_dep (top level) is looked up even with -Dtests=false.
if benchmark_dep.found() and gstcheck_dep.found()
  ae_perf = executable('ae-perf', 'ae-perf.cpp', 'ae-perf-decision.cpp', 'ae-perf-loop.cpp',
    cpp_args : [
      # Defaults only: GST_PLUGIN_PATH_1_0 / GST_REGISTRY_1_0 override them at run time.
      '-DAE_PERF_PLUGIN_DIR="@0@"'.format(meson.project_build_root() / 'gst'),
      '-DAE_PERF_REGISTRY="@0@"'.format(meson.current_build_dir() / 'ae-perf-registry.bin'),
    ],
    dependencies : [core_dep, gstae_dep, gst_dep, gstcheck_dep, benchmark_dep],
    install : false)
  # `meson test --benchmark` runs a short pass; docs/performance.md has the full command.
  benchmark('ae-perf', ae_perf,
    args : ['--benchmark_min_time=0.05'],
    depends : gst_plugin,
    timeout : 300)
endif

# ae-record: runs a pipeline and writes its autoexposure and apriltag messages as CSV
# (scripts/demo.sh).
ae_record = executable('ae-record', 'ae-record.cpp',
  dependencies : [gst_dep],
  install : true)

# ae-gamma-reference: Shim's fast γ̂ against a full-resolution reference (docs/performance.md).
executable('ae-gamma-reference', 'ae-gamma-reference.cpp',
  dependencies : [core_dep],
  install : false)

# ae-calibrate: camera response calibration from an exposure sweep (docs/camera-response.md).
executable('ae-calibrate', 'ae-calibrate.cpp',
  dependencies : [core_dep, gstae_dep, gst_dep, gstvideo_dep],
  install : true)

# ae-make-stack: an exposure stack rendered from a radiance scene (docs/elements.md).
ae_make_stack = executable('ae-make-stack', 'ae-make-stack.cpp',
  dependencies : [core_dep],
  install : true)

# ae-bench: every controller in closed loop against the oracle, with feature
# counts (docs/benchmarks.md). The measures live in a library of their own so
# that tests and later tools can reuse them.
if opencv_bench_found and apriltag_dep.found()
  bench_lib = static_library('ae_bench',
    'bench/feature_counts.cpp',
    'bench/feature_tracking.cpp',
    'bench/report.cpp',
    'bench/result_table.cpp',
    'bench/run_measure.cpp',
    'bench/detection_measure.cpp',
    'bench/line_measure.cpp',
    'bench/paper_cases_bench.cpp',
    'bench/rig_bench.cpp',
    'bench/task_measures.cpp',
    dependencies : [core_dep, tags_dep, opencv_bench_dep])
  ae_bench = executable('ae-bench', 'ae-bench.cpp',
    link_with : bench_lib,
    dependencies : [core_dep, tags_dep, opencv_bench_dep],
    install : true)
else
  message('ae-bench: OpenCV features2d/video/calib3d or AprilTag not found, not built')
endif
