# The AprilTag patterns the simulator draws, from the AprilTag library itself,
# and the library's detector: the apriltag element's, the closed loops' and
# the benchmarks'.
# Kept out of the core library, which depends on OpenCV only.
if apriltag_dep.found()
  tags_lib = static_library('ae_tags', 'apriltag_pattern.cpp', 'tag_detector.cpp',
    'tag_families.cpp', 'tag_overlay.cpp',
    include_directories : core_inc,
    dependencies : [opencv_dep, apriltag_dep],
    pic : true)
  tags_dep = declare_dependency(link_with : tags_lib,
    include_directories : core_inc,
    dependencies : [core_dep, apriltag_dep])
else
  tags_dep = dependency('', required : false)
endif
