/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>

/*
 * What v4l2src's own properties cannot tell: a control's range and current
 * value, read from the device it has open (its `device-fd`). v4l2src only
 * writes controls (`extra-controls`); without an open device (or for a
 * stand-in element) these answer FALSE.
 */
struct AeV4l2Control {
  double minimum = 0.0;
  double maximum = 0.0;
  double value = 0.0;
};

/* TRUE when @v4l2src has its device open (then a control it lacks is not
 * there, rather than unknown). */
gboolean ae_v4l2_has_device (GstElement * v4l2src);

/* Reads @name ("exposure_time_absolute", "gain", "analogue_gain",
 * "focus_absolute", "auto_exposure", "gain_automatic",
 * "focus_automatic_continuous") from @v4l2src's open device. */
gboolean ae_v4l2_query_control (GstElement * v4l2src, const char *name, AeV4l2Control * out);
