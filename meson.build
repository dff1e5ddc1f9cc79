project('autoexposure', 'cpp', 'c',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 0.63',
  default_options : ['cpp_std=c++17', 'c_std=gnu11', 'warning_level=1',
                     'buildtype=release', 'b_ndebug=if-release'])

cxx = meson.get_compiler('cpp')
cc = meson.get_compiler('c')

# GStreamer's warning flags (as gst-plugins-good uses them), kept where the
# compiler knows them.
warning_flags = [
  '-Wmissing-declarations', '-Wredundant-decls', '-Wwrite-strings',
  '-Wformat', '-Wformat-security', '-Winit-self', '-Wmissing-include-dirs',
  '-Waddress', '-Wno-multichar', '-Wvla', '-Wpointer-arith',
  '-Wundef', '-Wshadow=local',
]
add_project_arguments(cxx.get_supported_arguments(warning_flags), language : 'cpp')
add_project_arguments(cc.get_supported_arguments(warning_flags + [
  '-Wmissing-prototypes', '-Wold-style-definition', '-Wnested-externs',
  '-Wdeclaration-after-statement']), language : 'c')
add_project_arguments('-fvisibility=hidden', language : ['c', 'cpp'])

# Sanitizer builds use meson's own b_sanitize (address,undefined or thread;
# see docs/reliability.md). Frame pointers give whole stacks in the reports.
sanitize = get_option('b_sanitize')
if sanitize != 'none'
  add_project_arguments('-fno-omit-frame-pointer', language : ['c', 'cpp'])
  # Tests skip their per-frame time bounds: instrumented code is 2-15x slower.
  add_project_arguments('-DAE_SANITIZED=1', language : ['c', 'cpp'])
endif

# libFuzzer targets (tests/fuzz, scripts/fuzz.sh): everything is built with
# coverage instrumentation and ASan+UBSan, so the fuzzer is guided by the
# core's and the event helpers' branches, not only the target's; only the
# targets link libFuzzer's main(). Shared libraries leave the sanitizer
# runtime to the executable, hence b_lundef=false.
if get_option('fuzzing')
  if cxx.get_id() != 'clang' or cc.get_id() != 'clang'
    error('-Dfuzzing=true needs clang: CC=clang CXX=clang++ meson setup -Dfuzzing=true -Db_lundef=false …')
  endif
  if get_option('b_lundef')
    error('-Dfuzzing=true needs -Db_lundef=false (the sanitizer runtime is linked into executables only)')
  endif
  add_project_arguments('-fsanitize=fuzzer-no-link,address,undefined',
    '-fno-sanitize-recover=undefined', '-fno-omit-frame-pointer', language : ['c', 'cpp'])
  add_project_link_arguments('-fsanitize=address,undefined', language : ['c', 'cpp'])
endif

gst_req = '>= 1.22'
gst_dep = dependency('gstreamer-1.0', version : gst_req)
gstbase_dep = dependency('gstreamer-base-1.0', version : gst_req)
gstvideo_dep = dependency('gstreamer-video-1.0', version : gst_req)
gstcheck_dep = dependency('gstreamer-check-1.0', version : gst_req, required : get_option('tests'))
thread_dep = dependency('threads')

# OpenCV: the .pc file ships only with the all-in-one libopencv-dev; the
# narrower -dev packages the core needs are found by library name.
opencv_dep = dependency('opencv4', required : false)
if not opencv_dep.found()
  opencv_libs = []
  foreach m : ['core', 'imgproc', 'imgcodecs']
    opencv_libs += cxx.find_library('opencv_' + m)
  endforeach
  opencv_inc = get_option('opencv-include-dir')
  opencv_dep = declare_dependency(dependencies : opencv_libs,
    compile_args : ['-isystem', opencv_inc])
endif

# The benchmark tools also count features (FAST, Shi-Tomasi, SIFT), track them
# (pyramidal KLT) and check the tracks (RANSAC homography); the core does not.
opencv_bench_libs = []
foreach m : ['features2d', 'video', 'calib3d']
  opencv_bench_libs += cxx.find_library('opencv_' + m, required : false)
endforeach
opencv_bench_found = true
foreach l : opencv_bench_libs
  opencv_bench_found = opencv_bench_found and l.found()
endforeach
opencv_bench_dep = declare_dependency(dependencies : [opencv_dep] + opencv_bench_libs)

# AprilTag 3 (feature option 'apriltag'): the apriltag element and the
# simulator's tag patterns. Its .pc file has no include flags (headers are
# included as <apriltag/…>); without it the library is looked up by name. The
# image helpers (image_u8_destroy) live in the library's -utils part.
apriltag_opt = get_option('apriltag')
apriltag_dep = dependency('', required : false)
if not apriltag_opt.disabled()
  apriltag_lib = dependency('apriltag', version : '>= 3', required : false)
  if not apriltag_lib.found()
    apriltag_lib = cxx.find_library('apriltag', has_headers : ['apriltag/apriltag.h'],
      required : apriltag_opt)
  endif
  if apriltag_lib.found()
    apriltag_dep = declare_dependency(dependencies : [apriltag_lib,
      cxx.find_library('apriltag-utils', required : false)])
  endif
endif

aravis_dep = dependency('aravis-0.8', required : get_option('aravis'))

# The plugin goes under the prefix unless -Dplugins-dir says otherwise; its
# RUNPATH finds the helper library (gst/meson.build) wherever that is.
plugins_install_dir = get_option('plugins-dir')
if plugins_install_dir == ''
  plugins_install_dir = get_option('libdir') / 'gstreamer-1.0'
elif plugins_install_dir == 'system'
  plugins_install_dir = gst_dep.get_variable('pluginsdir')
endif

subdir('include')
subdir('src')
subdir('gst')
if get_option('tools')
  subdir('tools')
endif
if get_option('examples')
  subdir('examples')
endif
if get_option('tests')
  subdir('tests')
endif
