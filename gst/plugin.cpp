/* SPDX-License-Identifier: LGPL-2.1-or-later */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include <gst/gst.h>

#include "gstautoexposure.h"
#include "gsthdrsimsrc.h"
#ifdef HAVE_APRILTAG
#include "gstapriltag.h"
#endif

static gboolean
plugin_init (GstPlugin * plugin)
{
  gboolean ok = FALSE;

  ok |= GST_ELEMENT_REGISTER (autoexposure, plugin);
  ok |= GST_ELEMENT_REGISTER (hdrsimsrc, plugin);
#ifdef HAVE_APRILTAG
  ok |= GST_ELEMENT_REGISTER (apriltag, plugin);
#endif
  return ok;
}

GST_PLUGIN_DEFINE (GST_VERSION_MAJOR, GST_VERSION_MINOR, autoexposure,
    "Exposure, gain and focus control for robot cameras, and a simulated HDR camera",
    plugin_init, VERSION, "LGPL", "autoexposure", "https://example.invalid/autoexposure")
