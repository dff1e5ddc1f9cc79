# The simulated camera: sensor model, scenes, illumination and motion scripts.
sim_sources = files(
  'spec_parser.cpp',
  'illumination_script.cpp',
  'motion_path.cpp',
  'target_script.cpp',
  'gaussian_noise.cpp',
  'response_curve.cpp',
  'sensor_model.cpp',
  'radiance_statistics.cpp',
  'radiance_file_scene.cpp',
  'procedural_room_scene.cpp',
  'scene_source.cpp',
  'exposure_stack.cpp',
  'defocus_blur.cpp',
  'frame_renderer.cpp',
  'closed_loop.cpp',
)
