# Example applications: embed.cpp (here), embed.py and pipelines.sh (run from
# the source tree). Run them with the plugin on the path, e.g.
#   GST_PLUGIN_PATH=build/gst build/examples/embed
executable('embed', 'embed.cpp',
  dependencies : [gst_dep],
  install : false)
