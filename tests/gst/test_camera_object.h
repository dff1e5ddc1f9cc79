/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* A stand-in camera for element tests: an element with the property shapes
 * real sources have (integer µs exposure, float gain, an auto switch). */
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define TEST_TYPE_CAMERA (test_camera_get_type ())
G_DECLARE_FINAL_TYPE (TestCamera, test_camera, TEST, CAMERA, GstElement)

/* What the camera does with an exposure or gain write (fault tests). */
typedef enum {
  TEST_CAMERA_WRITES_APPLY = 0,  /* stored as asked */
  TEST_CAMERA_WRITES_IGNORED,    /* dropped silently: the old value stays */
  TEST_CAMERA_WRITES_CLAMPED,    /* the camera's real range is narrower than its
                                  * property says: stored clamped to real_max_us */
} TestCameraWriteMode;

struct _TestCamera {
  GstElement parent;
  gint exposure_us;      /* "exposure", 1 .. 1000000 */
  gfloat gain_db;        /* "gain", 0 .. 30 */
  gboolean exposure_auto;/* "exposure-auto" */
  guint writes;          /* exposure writes seen */
  guint write_delay_ms;  /* each exposure write blocks this long, like aravissrc's lock */
  TestCameraWriteMode write_mode;  /* guarded by the object lock */
  gint real_max_us;      /* TEST_CAMERA_WRITES_CLAMPED: longest exposure it really takes */
  guint ignored;         /* exposure and gain writes dropped or clamped */
  /* Each exposure write blocks until test_camera_release_writes() (or
   * 20 s), like a GigE camera unplugged mid-write. */
  gboolean block_writes;
  guint blocked;         /* writes blocked now */
  GCond released;
};

/* Lets every blocked exposure write return and later ones go through. */
void test_camera_release_writes (TestCamera * cam);

/* A type named like v4l2src's, with its extra-controls property: the
 * element must drive it through controls, not properties. */
GType fake_v4l2src_get_type (void);
GstStructure *fake_v4l2src_controls (GstElement * e);
/* One control of its extra-controls; -1 when it is not there. */
gint fake_v4l2src_control (GstElement * e, const char *name);

G_END_DECLS
