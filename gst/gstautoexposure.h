/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/base/gstbasetransform.h>

G_BEGIN_DECLS

#define GST_TYPE_AUTOEXPOSURE (gst_autoexposure_get_type ())
G_DECLARE_FINAL_TYPE (GstAutoexposure, gst_autoexposure, GST, AUTOEXPOSURE, GstBaseTransform)

/* Values of the `algorithm` property; the same order as autoexposure::Algorithm. */
typedef enum {
  GST_AUTOEXPOSURE_ALGORITHM_MEAN,
  GST_AUTOEXPOSURE_ALGORITHM_DETECTION_FOCUS,
  GST_AUTOEXPOSURE_ALGORITHM_GAMMA_LINEAR,
  GST_AUTOEXPOSURE_ALGORITHM_GAMMA_NONLINEAR,
  GST_AUTOEXPOSURE_ALGORITHM_GRADIENT_ASCENT,
  GST_AUTOEXPOSURE_ALGORITHM_NOISE_AWARE,
  GST_AUTOEXPOSURE_ALGORITHM_PARTICLE_FILTER,
  GST_AUTOEXPOSURE_ALGORITHM_SWEEP,
  GST_AUTOEXPOSURE_ALGORITHM_OFF,
} GstAutoexposureAlgorithm;

typedef enum {
  GST_AUTOEXPOSURE_METERING_FRAME,
  GST_AUTOEXPOSURE_METERING_CENTRE_WEIGHTED,
} GstAutoexposureMetering;

/* Values of the `probe-frames` property: what happens to a frame taken at a probe setting. */
typedef enum {
  GST_AUTOEXPOSURE_PROBE_FRAMES_PASS,
  GST_AUTOEXPOSURE_PROBE_FRAMES_MARK,
  GST_AUTOEXPOSURE_PROBE_FRAMES_DROP,
} GstAutoexposureProbeFrames;

/* Values of the `autofocus` property. */
typedef enum {
  GST_AUTOEXPOSURE_AUTOFOCUS_NONE,
  GST_AUTOEXPOSURE_AUTOFOCUS_CONTRAST,
} GstAutoexposureAutofocus;

/* Values of the `gain-units` property (the order of AeGainUnits). */
typedef enum {
  GST_AUTOEXPOSURE_GAIN_UNITS_AUTO,
  GST_AUTOEXPOSURE_GAIN_UNITS_DB,
  GST_AUTOEXPOSURE_GAIN_UNITS_LINEAR,
  GST_AUTOEXPOSURE_GAIN_UNITS_RAW,
} GstAutoexposureGainUnits;

#define GST_TYPE_AUTOEXPOSURE_ALGORITHM (gst_autoexposure_algorithm_get_type ())
GType gst_autoexposure_algorithm_get_type (void);
#define GST_TYPE_AUTOEXPOSURE_METERING (gst_autoexposure_metering_get_type ())
GType gst_autoexposure_metering_get_type (void);
#define GST_TYPE_AUTOEXPOSURE_PROBE_FRAMES (gst_autoexposure_probe_frames_get_type ())
GType gst_autoexposure_probe_frames_get_type (void);
#define GST_TYPE_AUTOEXPOSURE_AUTOFOCUS (gst_autoexposure_autofocus_get_type ())
GType gst_autoexposure_autofocus_get_type (void);
#define GST_TYPE_AUTOEXPOSURE_GAIN_UNITS (gst_autoexposure_gain_units_get_type ())
GType gst_autoexposure_gain_units_get_type (void);

GST_ELEMENT_REGISTER_DECLARE (autoexposure);

G_END_DECLS
