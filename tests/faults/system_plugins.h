/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstring>
#include <string>

#include <glib.h>

/*
 * The test environment keeps the system plugins out; capsfilter, fakesink
 * and the other core elements live there (GST_PLUGIN_SYSTEM_DIR names the
 * directory): it is added to GST_PLUGIN_PATH_1_0 before gst_init(). A
 * registry of our own ("…-faults.bin") keeps the shared one, which lacks
 * them, from being rescanned by every test.
 */
inline void
add_system_plugins ()
{
  const char *dir = g_getenv ("GST_PLUGIN_SYSTEM_DIR");
  const char *path = g_getenv ("GST_PLUGIN_PATH_1_0");
  if (dir == nullptr || *dir == '\0')
    return;
  std::string joined = path && *path ? std::string (path) + G_SEARCHPATH_SEPARATOR_S + dir : dir;
  g_setenv ("GST_PLUGIN_PATH_1_0", joined.c_str (), TRUE);
  const char *registry = g_getenv ("GST_REGISTRY_1_0");
  if (registry != nullptr && g_str_has_suffix (registry, ".bin")
      && !g_str_has_suffix (registry, "-faults.bin")) {
    std::string own (registry, std::strlen (registry) - 4);
    g_setenv ("GST_REGISTRY_1_0", (own + "-faults.bin").c_str (), TRUE);
  }
}
