/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* A stand-in camera for element tests: an element with the property shapes
 * real sources have (integer µs exposure, float gain, an auto switch). */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define TEST_TYPE_CAMERA (test_camera_get_type ())
G_DECLARE_FINAL_TYPE (TestCamera, test_camera, TEST, CAMERA, GstElement)

struct _TestCamera {
  GstElement parent;
  gint exposure_us;      /* "exposure", 1 .. 1000000 */
  gfloat gain_db;        /* "gain", 0 .. 30 */
  gboolean exposure_auto;/* "exposure-auto" */
  guint writes;          /* exposure writes seen */
  guint write_delay_ms;  /* each exposure write blocks this long, like aravissrc's lock */
};

/* A type named like v4l2src's, with its extra-controls property: the
 * element must drive it through controls, not properties. */
GType fake_v4l2src_get_type (void);
GstStructure *fake_v4l2src_controls (GstElement * e);

G_END_DECLS
