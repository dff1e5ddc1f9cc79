/* SPDX-License-Identifier: LGPL-2.1-or-later */
/**
 * SECTION:element-autoexposure
 * @title: autoexposure
 *
 * Meters every buffer and drives the exposure, gain and focus of the camera
 * source upstream with the chosen algorithm. The element never changes the
 * pixels; it adds a #GstAeFrameSettingsMeta (what the frame was taken with)
 * to every buffer that has none and posts an `autoexposure` element message
 * every `message-interval` frames.
 *
 * The camera is found by walking upstream to the nearest element with a
 * numeric `exposure-property` (or is given with `source` / `source-name`).
 * The element's own `exposure`, `gain` and `focus` properties hold the
 * commanded values and are bound to the source's properties; writes happen
 * on a worker thread so the streaming thread never waits for the camera.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 hdrsimsrc ! autoexposure ! videoconvert ! autovideosink
 * gst-launch-1.0 aravissrc camera-name=MY-CAMERA do-timestamp=true ! video/x-raw,format=GRAY8 ! autoexposure target=0.4 ! fakesink
 * gst-launch-1.0 v4l2src ! autoexposure roi=0.25,0.25,0.5,0.5 ! videoconvert ! autovideosink
 * ]|
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstautoexposure.h"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gst/video/video.h>

#include "autoexposure/contrast_autofocus.h"
#include "autoexposure/controller.h"
#include "autoexposure/exposure_loop.h"
#include "autoexposure/metering.h"
#include "autoexposure/probe_budget.h"
#include "gst/autoexposure/frame-settings-meta.h"
#include "detection_store.h"
#include "enum_type.h"
#include "gst/autoexposure/detection-event.h"
#include "image_view_from_buffer.h"
#include "parameter_structure.h"
#include "rig_membership.h"
#include "settings_warnings.h"
#include "source_actuator.h"

GST_DEBUG_CATEGORY (gst_autoexposure_debug);
#define GST_CAT_DEFAULT gst_autoexposure_debug

namespace ae = autoexposure;

enum {
  PROP_0,
  PROP_ALGORITHM,
  PROP_SOURCE,
  PROP_SOURCE_NAME,
  PROP_EXPOSURE_PROPERTY,
  PROP_GAIN_PROPERTY,
  PROP_FOCUS_PROPERTY,
  PROP_EXPOSURE,
  PROP_GAIN,
  PROP_FOCUS,
  PROP_EXPOSURE_MIN,
  PROP_EXPOSURE_MAX,
  PROP_GAIN_MIN,
  PROP_GAIN_MAX,
  PROP_FOCUS_MIN,
  PROP_FOCUS_MAX,
  PROP_FLICKER_PERIOD,
  PROP_LIMIT_TO_FRAME_PERIOD,
  PROP_TARGET,
  PROP_METERING,
  PROP_ROI,
  PROP_CONTROL_DELAY,
  PROP_MESSAGE_INTERVAL,
  PROP_PARAMETERS,
  PROP_BIT_DEPTH,
  PROP_CRF_FILE,
  PROP_DETECTION_TIMEOUT,
  PROP_PROBE_FRAMES,
  PROP_AUTOFOCUS,
  PROP_RESTORE_ON_STOP,
  PROP_PROBE_BUDGET,
  PROP_GAIN_UNITS,
  PROP_GROUP,
  PROP_EXPOSURE_OFFSET,
  N_PROPERTIES
};

static GParamSpec *properties[N_PROPERTIES];

struct AeStream;
static void reset_stream (AeStream * st);

#define DEFAULT_ALGORITHM GST_AUTOEXPOSURE_ALGORITHM_MEAN
#define DEFAULT_EXPOSURE_US 10000.0
#define DEFAULT_EXPOSURE_MIN_US 1.0
#define DEFAULT_EXPOSURE_MAX_US 1.0e6
#define DEFAULT_GAIN_MIN_DB 0.0
#define DEFAULT_GAIN_MAX_DB 24.0
#define FOCUS_RANGE 1.0e9
#define DEFAULT_TARGET 0.4
#define DEFAULT_CONTROL_DELAY 0
#define DEFAULT_MESSAGE_INTERVAL 1
#define DEFAULT_DETECTION_TIMEOUT (500 * GST_MSECOND)
#define DEFAULT_PROBE_FRAMES GST_AUTOEXPOSURE_PROBE_FRAMES_MARK
#define DEFAULT_AUTOFOCUS GST_AUTOEXPOSURE_AUTOFOCUS_NONE
#define DEFAULT_RESTORE_ON_STOP TRUE
#define DEFAULT_PROBE_BUDGET ae::kDefaultProbeBudget

/* User-visible configuration, guarded by the object lock. */
struct AeConfig {
  GstAutoexposureAlgorithm algorithm = DEFAULT_ALGORITHM;
  GstElement *source = nullptr;
  std::string source_name;
  AeDriveNames drive{"exposure", "gain", ""};
  ae::ExposureSettings commanded;
  gboolean exposure_set = FALSE;  /* the user chose a start value */
  gboolean gain_set = FALSE;
  gboolean focus_set = FALSE;
  SettingsWarnings settings_warnings;  /* rejected values, kept until there is a bus */
  ae::ExposureLimits limits;
  gboolean limit_to_frame_period = TRUE;
  double target = DEFAULT_TARGET;
  GstAutoexposureMetering metering = GST_AUTOEXPOSURE_METERING_FRAME;
  gboolean has_roi = FALSE;
  ae::NormalizedRect roi;
  guint control_delay = DEFAULT_CONTROL_DELAY;
  guint message_interval = DEFAULT_MESSAGE_INTERVAL;
  GstStructure *parameters = nullptr;
  guint bit_depth = 0;
  std::string crf_spec;           /* "" = builtin:default */
  ae::CameraResponse response;    /* loaded from crf_spec */
  guint generation = 0;           /* bumped on every change the stream must see */
  guint command_generation = 0;   /* bumped when the application sets exposure/gain/focus */
  guint crf_generation = 0;       /* bumped when a new camera response is loaded */
  guint64 detection_timeout = DEFAULT_DETECTION_TIMEOUT;
  GstAutoexposureProbeFrames probe_frames = DEFAULT_PROBE_FRAMES;
  GstAutoexposureAutofocus autofocus = DEFAULT_AUTOFOCUS;
  gboolean restore_on_stop = DEFAULT_RESTORE_ON_STOP;
  double probe_budget = DEFAULT_PROBE_BUDGET;
};

/* State of the streaming thread only. */
struct AeStream {
  AeFrameLayout layout;
  gboolean have_layout = FALSE;
  guint seen_generation = G_MAXUINT;
  std::unique_ptr<ae::Controller> controller;
  GstAutoexposureAlgorithm controller_algorithm = GST_AUTOEXPOSURE_ALGORITHM_OFF;
  GstAutoexposureAutofocus controller_autofocus = DEFAULT_AUTOFOCUS;
  GstAutoexposureProbeFrames probe_frames = DEFAULT_PROBE_FRAMES;
  double probe_budget = DEFAULT_PROBE_BUDGET;
  ae::MeteringSpec metering;
  double target = DEFAULT_TARGET;
  guint message_interval = DEFAULT_MESSAGE_INTERVAL;
  guint bit_depth = 0;
  ae::ExposureLimits user_limits;
  gboolean limit_to_frame_period = TRUE;
  gboolean have_camera_bounds = FALSE;
  ae::ExposureLimits camera_bounds;
  ae::ExposureLoop loop;            /* pairing, limits in force, requests, delay */
  gboolean attach_tried = FALSE;
  gboolean warned_no_source = FALSE;  /* 'source-name' names nothing (yet) */
  gboolean source_by_name = FALSE;    /* the camera driven was found by 'source-name' */
  ae::ExposureSettings last_submitted;
  gboolean submitted_any = FALSE;
  guint seen_command_generation = 0;
  gboolean configured = FALSE;
  guint applied_crf_generation = 0;
  GstStructure *applied_parameters = nullptr;  /* what the controller was made with */
  gboolean warned_short_buffer = FALSE;
  gboolean source_live = TRUE;      /* a non-live source waits for each write */
  gboolean warned_slow_write = FALSE;
  guint64 detection_timeout = DEFAULT_DETECTION_TIMEOUT;
};

static void
reset_stream (AeStream * st)
{
  if (st->applied_parameters)
    gst_structure_free (st->applied_parameters);
  *st = AeStream ();
}

struct _GstAutoexposure {
  GstBaseTransform parent;
  AeConfig *config;
  AeStream *stream;
  SourceActuator *actuator;
  DetectionStore *detections;  /* written from the detector's thread */
  RigMembership *rig;          /* group, exposure-offset: one decision for several cameras */
};

G_DEFINE_TYPE (GstAutoexposure, gst_autoexposure, GST_TYPE_BASE_TRANSFORM);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (autoexposure, "autoexposure", GST_RANK_NONE,
    GST_TYPE_AUTOEXPOSURE,
    GST_DEBUG_CATEGORY_INIT (gst_autoexposure_debug, "autoexposure", 0,
        "exposure, gain and focus control"));

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS (AE_SUPPORTED_CAPS));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (AE_SUPPORTED_CAPS));

GType
gst_autoexposure_algorithm_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_AUTOEXPOSURE_ALGORITHM_MEAN, "Mean brightness towards target", "mean"},
    {GST_AUTOEXPOSURE_ALGORITHM_DETECTION_FOCUS,
        "Mean brightness over detected targets (thesis §3.3)",
        "detection-focus"},
    {GST_AUTOEXPOSURE_ALGORITHM_GAMMA_LINEAR,
        "Shim 2014 gradient information, linear update", "gamma-linear"},
    {GST_AUTOEXPOSURE_ALGORITHM_GAMMA_NONLINEAR,
        "Shim 2019 gradient information, non-linear update",
        "gamma-nonlinear"},
    {GST_AUTOEXPOSURE_ALGORITHM_GRADIENT_ASCENT,
        "Zhang 2017 soft-percentile gradient ascent", "gradient-ascent"},
    {GST_AUTOEXPOSURE_ALGORITHM_NOISE_AWARE,
        "Shin 2019 gradient, entropy and noise with Nelder-Mead",
        "noise-aware"},
    {GST_AUTOEXPOSURE_ALGORITHM_PARTICLE_FILTER,
        "Nguyen & Jeon particle filter over exposure and focus levels, entropy of Sobel "
        "gradient (drives focus itself; probe frames)", "particle-filter"},
    {GST_AUTOEXPOSURE_ALGORITHM_SWEEP,
        "Scan every exposure x focus level, hold the best by entropy of Sobel gradient "
        "(drives focus itself; probe frames)", "sweep"},
    {GST_AUTOEXPOSURE_ALGORITHM_OFF, "Meter only, drive nothing", "off"},
    {0, NULL, NULL}
  };
  return ae_enum_type_once (&type, "GstAutoexposureAlgorithm", values);
}

GType
gst_autoexposure_metering_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_AUTOEXPOSURE_METERING_FRAME, "Every pixel weighs the same", "frame"},
    {GST_AUTOEXPOSURE_METERING_CENTRE_WEIGHTED, "Gaussian weight around the centre",
        "centre-weighted"},
    {0, NULL, NULL}
  };
  return ae_enum_type_once (&type, "GstAutoexposureMetering", values);
}

GType
gst_autoexposure_probe_frames_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_AUTOEXPOSURE_PROBE_FRAMES_PASS, "Pass probe frames unmarked", "pass"},
    {GST_AUTOEXPOSURE_PROBE_FRAMES_MARK,
        "Pass probe frames with the PROBE flag in their frame-settings meta", "mark"},
    {GST_AUTOEXPOSURE_PROBE_FRAMES_DROP, "Drop probe frames", "drop"},
    {0, NULL, NULL}
  };
  return ae_enum_type_once (&type, "GstAutoexposureProbeFrames", values);
}

GType
gst_autoexposure_autofocus_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_AUTOEXPOSURE_AUTOFOCUS_NONE, "The algorithm alone (focus only if it drives it)",
        "none"},
    {GST_AUTOEXPOSURE_AUTOFOCUS_CONTRAST,
        "Contrast autofocus (hill climbing on Tenengrad / mean^2) next to an exposure-only "
        "algorithm", "contrast"},
    {0, NULL, NULL}
  };
  return ae_enum_type_once (&type, "GstAutoexposureAutofocus", values);
}

GType
gst_autoexposure_gain_units_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_AUTOEXPOSURE_GAIN_UNITS_AUTO, "By source: raw for v4l2src and for aravissrc "
          "cameras with only GainRaw, dB otherwise", "auto"},
    {GST_AUTOEXPOSURE_GAIN_UNITS_DB, "Decibels, as the controllers compute", "db"},
    {GST_AUTOEXPOSURE_GAIN_UNITS_LINEAR, "A linear factor, 10^(dB/20) (libcamera's "
          "analogue gain)", "linear"},
    {GST_AUTOEXPOSURE_GAIN_UNITS_RAW, "The source's own units, unconverted: gain, "
          "gain-min and gain-max are in them", "raw"},
    {0, NULL, NULL}
  };
  return ae_enum_type_once (&type, "GstAutoexposureGainUnits", values);
}

static_assert (GST_AUTOEXPOSURE_GAIN_UNITS_RAW == (int) AE_GAIN_UNITS_RAW
    && GST_AUTOEXPOSURE_GAIN_UNITS_LINEAR == (int) AE_GAIN_UNITS_LINEAR
    && GST_AUTOEXPOSURE_GAIN_UNITS_DB == (int) AE_GAIN_UNITS_DB,
    "gain-units values follow AeGainUnits");

static ae::Algorithm
to_core_algorithm (GstAutoexposureAlgorithm a)
{
  return static_cast<ae::Algorithm> (a);
}

/* The algorithms that search focus themselves; autofocus=contrast is ignored for them. */
static gboolean
drives_focus_itself (GstAutoexposureAlgorithm algorithm)
{
  return algorithm == GST_AUTOEXPOSURE_ALGORITHM_PARTICLE_FILTER
      || algorithm == GST_AUTOEXPOSURE_ALGORITHM_SWEEP;
}

/* A controller of @algorithm, wrapped in contrast autofocus when asked and it makes sense. */
static std::unique_ptr<ae::Controller>
new_controller (GstAutoexposureAlgorithm algorithm, GstAutoexposureAutofocus autofocus,
    std::string * error)
{
  auto c = ae::create_controller (to_core_algorithm (algorithm), error);
  if (c && autofocus == GST_AUTOEXPOSURE_AUTOFOCUS_CONTRAST && !drives_focus_itself (algorithm))
    c = ae::with_contrast_autofocus (std::move (c));
  return c;
}

/*
 * Checks @s against a fresh controller of @algorithm. TRUE when it fits or
 * when there is no controller to check against yet (it is checked again
 * when one is made).
 */
static gboolean
parameters_fit (GstAutoexposureAlgorithm algorithm, GstAutoexposureAutofocus autofocus,
    const GstStructure * s, std::string * error)
{
  ae::ParameterList list;
  if (!ae_structure_to_parameters (s, &list, error))
    return FALSE;
  std::string ignored;
  auto c = new_controller (algorithm, autofocus, &ignored);
  if (!c)
    return TRUE;
  return c->parameters ().set (list, error);
}

static void
gst_autoexposure_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (object);
  AeConfig *c = self->config;
  std::string why;
  gboolean notify = FALSE;
  const char *rejected = NULL;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_ALGORITHM:{
      auto a = (GstAutoexposureAlgorithm) g_value_get_enum (value);
      if (a != c->algorithm) {
        c->algorithm = a;
        notify = TRUE;
      }
      break;
    }
    case PROP_SOURCE:{
      GstElement *e = GST_ELEMENT (g_value_dup_object (value));
      if (c->source)
        gst_object_unref (c->source);
      c->source = e;
      notify = TRUE;
      break;
    }
    case PROP_SOURCE_NAME:{
      const gchar *s = g_value_get_string (value);
      c->source_name = s ? s : "";
      notify = TRUE;
      break;
    }
    case PROP_RESTORE_ON_STOP:
      c->restore_on_stop = g_value_get_boolean (value);
      break;
    case PROP_GAIN_UNITS:
      c->drive.gain_units = (AeGainUnits) g_value_get_enum (value);
      notify = TRUE;
      break;
    case PROP_EXPOSURE_PROPERTY:
    case PROP_GAIN_PROPERTY:
    case PROP_FOCUS_PROPERTY:{
      const gchar *s = g_value_get_string (value);
      std::string &dst = prop_id == PROP_EXPOSURE_PROPERTY ? c->drive.exposure :
          prop_id == PROP_GAIN_PROPERTY ? c->drive.gain : c->drive.focus;
      dst = s ? s : "";
      notify = TRUE;
      break;
    }
    case PROP_EXPOSURE:
    case PROP_GAIN:
    case PROP_FOCUS:{
      double v = g_value_get_double (value);
      double &dst = prop_id == PROP_EXPOSURE ? c->commanded.exposure_us :
          prop_id == PROP_GAIN ? c->commanded.gain_db : c->commanded.focus;
      if (v != dst) {
        dst = v;
        notify = TRUE;
      }
      /* The application's own setting: a start value, and a request the
       * history must know. The worker's writes are neither. */
      if (!SourceActuator::in_worker ()) {
        if (prop_id == PROP_EXPOSURE)
          c->exposure_set = TRUE;
        else if (prop_id == PROP_GAIN)
          c->gain_set = TRUE;
        else
          c->focus_set = TRUE;
        c->command_generation++;
      }
      break;
    }
    case PROP_EXPOSURE_MIN:
    case PROP_EXPOSURE_MAX:
    case PROP_GAIN_MIN:
    case PROP_GAIN_MAX:
    case PROP_FOCUS_MIN:
    case PROP_FOCUS_MAX:
    case PROP_FLICKER_PERIOD:{
      ae::ExposureLimits l = c->limits;
      double *m = prop_id == PROP_EXPOSURE_MIN ? &l.exposure_min_us :
          prop_id == PROP_EXPOSURE_MAX ? &l.exposure_max_us :
          prop_id == PROP_GAIN_MIN ? &l.gain_min_db :
          prop_id == PROP_GAIN_MAX ? &l.gain_max_db :
          prop_id == PROP_FOCUS_MIN ? &l.focus_min :
          prop_id == PROP_FOCUS_MAX ? &l.focus_max : &l.flicker_period_us;
      /* The candidate pair must stay ordered; otherwise the old value stays. */
      *m = g_value_get_double (value);
      if (l.valid (&why)) {
        c->limits = l;
        notify = TRUE;
      } else {
        rejected = pspec->name;
      }
      break;
    }
    case PROP_LIMIT_TO_FRAME_PERIOD:
      c->limit_to_frame_period = g_value_get_boolean (value);
      notify = TRUE;
      break;
    case PROP_TARGET:
      c->target = g_value_get_double (value);
      notify = TRUE;
      break;
    case PROP_METERING:
      c->metering = (GstAutoexposureMetering) g_value_get_enum (value);
      notify = TRUE;
      break;
    case PROP_ROI:{
      const gchar *s = g_value_get_string (value);
      if (s == NULL || *s == '\0') {
        c->has_roi = FALSE;
        notify = TRUE;
      } else if (ae::NormalizedRect::parse (s, &c->roi, &why)) {
        c->has_roi = TRUE;
        notify = TRUE;
      } else {
        rejected = "roi";
      }
      break;
    }
    case PROP_CONTROL_DELAY:
      c->control_delay = g_value_get_uint (value);
      notify = TRUE;
      break;
    case PROP_MESSAGE_INTERVAL:
      c->message_interval = g_value_get_uint (value);
      notify = TRUE;
      break;
    case PROP_PARAMETERS:{
      const GstStructure *s = gst_value_get_structure (value);
      if (s == NULL) {
        if (c->parameters)
          gst_structure_free (c->parameters);
        c->parameters = NULL;
        notify = TRUE;
      } else if (parameters_fit (c->algorithm, c->autofocus, s, &why)) {
        if (c->parameters)
          gst_structure_free (c->parameters);
        c->parameters = gst_structure_copy (s);
        notify = TRUE;
      } else {
        rejected = "parameters";
      }
      break;
    }
    case PROP_BIT_DEPTH:
      c->bit_depth = g_value_get_uint (value);
      notify = TRUE;
      break;
    case PROP_DETECTION_TIMEOUT:
      c->detection_timeout = g_value_get_uint64 (value);
      notify = TRUE;
      break;
    case PROP_PROBE_FRAMES:
      c->probe_frames = (GstAutoexposureProbeFrames) g_value_get_enum (value);
      notify = TRUE;
      break;
    case PROP_AUTOFOCUS:
      c->autofocus = (GstAutoexposureAutofocus) g_value_get_enum (value);
      notify = TRUE;
      break;
    case PROP_CRF_FILE:{
      /* Loaded here so a bad file is refused at once with the old kept. */
      const gchar *spec = g_value_get_string (value);
      std::string text = spec ? spec : "";
      ae::CameraResponse loaded;
      if (ae::CameraResponse::open (text.empty ()? "builtin:default" : text, &loaded, &why)) {
        c->crf_spec = text;
        c->response = loaded;
        c->crf_generation++;
        notify = TRUE;
      } else {
        rejected = "crf-file";
      }
      break;
    }
    case PROP_GROUP:
      self->rig->set_group (g_value_get_string (value));
      notify = TRUE;
      break;
    case PROP_EXPOSURE_OFFSET:
      self->rig->set_offset_ev (g_value_get_double (value));
      notify = TRUE;
      break;
    case PROP_PROBE_BUDGET:{
      const double share = g_value_get_double (value);
      if (!std::isfinite (share)) {   /* the pspec's range does not catch NaN */
        rejected = "probe-budget";
        why = "not a number";
      } else if (share != c->probe_budget) {
        c->probe_budget = share;
        notify = TRUE;
      }
      break;
    }
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  /* The commanded values change every frame; only the rest reconfigures. */
  if (notify && prop_id != PROP_EXPOSURE && prop_id != PROP_GAIN && prop_id != PROP_FOCUS
      && prop_id != PROP_GROUP && prop_id != PROP_EXPOSURE_OFFSET)
    c->generation++;
  GST_OBJECT_UNLOCK (self);

  /* gst-launch sets properties before the element has a bus: the warning is
   * then kept and posted when the element starts (gst/settings_warnings.h). */
  if (rejected)
    c->settings_warnings.warn_rejected (GST_ELEMENT (self), GST_CAT_DEFAULT, rejected, why);
  if (notify)
    g_object_notify_by_pspec (object, pspec);
}

static void
gst_autoexposure_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (object);
  const AeConfig *c = self->config;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_ALGORITHM:
      g_value_set_enum (value, c->algorithm);
      break;
    case PROP_SOURCE:
      g_value_set_object (value, c->source);
      break;
    case PROP_SOURCE_NAME:
      g_value_set_string (value, c->source_name.c_str ());
      break;
    case PROP_RESTORE_ON_STOP:
      g_value_set_boolean (value, c->restore_on_stop);
      break;
    case PROP_EXPOSURE_PROPERTY:
      g_value_set_string (value, c->drive.exposure.c_str ());
      break;
    case PROP_GAIN_PROPERTY:
      g_value_set_string (value, c->drive.gain.c_str ());
      break;
    case PROP_FOCUS_PROPERTY:
      g_value_set_string (value, c->drive.focus.c_str ());
      break;
    case PROP_EXPOSURE:
      g_value_set_double (value, c->commanded.exposure_us);
      break;
    case PROP_GAIN:
      g_value_set_double (value, c->commanded.gain_db);
      break;
    case PROP_FOCUS:
      g_value_set_double (value, c->commanded.focus);
      break;
    case PROP_EXPOSURE_MIN:
      g_value_set_double (value, c->limits.exposure_min_us);
      break;
    case PROP_EXPOSURE_MAX:
      g_value_set_double (value, c->limits.exposure_max_us);
      break;
    case PROP_GAIN_MIN:
      g_value_set_double (value, c->limits.gain_min_db);
      break;
    case PROP_GAIN_MAX:
      g_value_set_double (value, c->limits.gain_max_db);
      break;
    case PROP_FOCUS_MIN:
      g_value_set_double (value, c->limits.focus_min);
      break;
    case PROP_FOCUS_MAX:
      g_value_set_double (value, c->limits.focus_max);
      break;
    case PROP_FLICKER_PERIOD:
      g_value_set_double (value, c->limits.flicker_period_us);
      break;
    case PROP_LIMIT_TO_FRAME_PERIOD:
      g_value_set_boolean (value, c->limit_to_frame_period);
      break;
    case PROP_TARGET:
      g_value_set_double (value, c->target);
      break;
    case PROP_METERING:
      g_value_set_enum (value, c->metering);
      break;
    case PROP_ROI:
      g_value_set_string (value, c->has_roi ? c->roi.to_string ().c_str () : "");
      break;
    case PROP_CONTROL_DELAY:
      g_value_set_uint (value, c->control_delay);
      break;
    case PROP_MESSAGE_INTERVAL:
      g_value_set_uint (value, c->message_interval);
      break;
    case PROP_PARAMETERS:
      gst_value_set_structure (value, c->parameters);
      break;
    case PROP_BIT_DEPTH:
      g_value_set_uint (value, c->bit_depth);
      break;
    case PROP_DETECTION_TIMEOUT:
      g_value_set_uint64 (value, self->config->detection_timeout);
      break;
    case PROP_PROBE_FRAMES:
      g_value_set_enum (value, c->probe_frames);
      break;
    case PROP_AUTOFOCUS:
      g_value_set_enum (value, c->autofocus);
      break;
    case PROP_CRF_FILE:
      g_value_set_string (value, c->crf_spec.c_str ());
      break;
    case PROP_PROBE_BUDGET:
      g_value_set_double (value, c->probe_budget);
      break;
    case PROP_GAIN_UNITS:
      g_value_set_enum (value, c->drive.gain_units);
      break;
    case PROP_GROUP:
      g_value_set_string (value, self->rig->group ().c_str ());
      break;
    case PROP_EXPOSURE_OFFSET:
      g_value_set_double (value, self->rig->offset_ev ());
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

/* The limits in force: the user's, the camera's and the frame period's. */
static void
update_limits (GstAutoexposure * self)
{
  AeStream *st = self->stream;
  const double period_us = st->limit_to_frame_period && st->have_layout && st->layout.fps_n > 0 ?
      1e6 * st->layout.fps_d / st->layout.fps_n : 0.0;
  std::string warning;
  st->loop.set_limits (ae::limits_in_force (st->user_limits,
          st->have_camera_bounds ? &st->camera_bounds : nullptr, period_us, &warning));
  if (!warning.empty ())
    GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS, ("%s", warning.c_str ()), (NULL));
}

static void
configure_controller (GstAutoexposure * self, const ae::ExposureSettings & start)
{
  AeStream *st = self->stream;
  if (!st->controller)
    return;
  st->controller->set_target (st->target);
  st->loop.reconfigure (start);
}

static gboolean
same_parameters (const GstStructure * a, const GstStructure * b)
{
  if (a == NULL || b == NULL)
    return a == b;
  return gst_structure_is_equal (a, b);
}

/* (Re)creates the controller of @algorithm with @params on top of its defaults. */
static void
make_controller (GstAutoexposure * self, GstAutoexposureAlgorithm algorithm,
    GstAutoexposureAutofocus autofocus, const GstStructure * params)
{
  AeStream *st = self->stream;
  std::string why;
  st->controller = algorithm == GST_AUTOEXPOSURE_ALGORITHM_OFF ? nullptr :
      new_controller (algorithm, autofocus, &why);
  st->loop.set_controller (st->controller.get ());
  if (!st->controller && algorithm != GST_AUTOEXPOSURE_ALGORITHM_OFF)
    GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS,
        ("Algorithm unavailable: %s. Frames pass through unchanged.", why.c_str ()), (NULL));
  if (autofocus == GST_AUTOEXPOSURE_AUTOFOCUS_CONTRAST
      && (drives_focus_itself (algorithm) || algorithm == GST_AUTOEXPOSURE_ALGORITHM_OFF))
    GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS,
        ("autofocus=contrast is ignored with algorithm=%s, which %s.",
            ae::algorithm_name (to_core_algorithm (algorithm)),
            algorithm == GST_AUTOEXPOSURE_ALGORITHM_OFF ? "drives nothing" :
            "searches focus itself"), (NULL));
  GST_OBJECT_LOCK (self);
  const gboolean focus_bound = !self->config->drive.focus.empty ();
  GST_OBJECT_UNLOCK (self);
  if (st->controller && !focus_bound && (drives_focus_itself (algorithm)
          || autofocus == GST_AUTOEXPOSURE_AUTOFOCUS_CONTRAST))
    GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS,
        ("algorithm=%s%s searches focus, but focus-property is empty: focus stays where it "
            "is (hdrsimsrc: focus-property=focus).",
            ae::algorithm_name (to_core_algorithm (algorithm)),
            drives_focus_itself (algorithm) ? "" : " with autofocus=contrast"), (NULL));
  st->controller_algorithm = algorithm;
  st->controller_autofocus = autofocus;
  if (st->applied_parameters)
    gst_structure_free (st->applied_parameters);
  st->applied_parameters = params ? gst_structure_copy (params) : NULL;
  if (st->controller && params) {
    ae::ParameterList list;
    if (!ae_structure_to_parameters (params, &list, &why)
        || !st->controller->parameters ().set (list, &why))
      GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS,
          ("parameters do not fit algorithm '%s': %s. Its defaults are used.",
              st->controller->name (), why.c_str ()), (NULL));
  }
}

/*
 * Takes a new configuration snapshot when the properties changed. Only what
 * changed is redone: a new algorithm or parameters make a new controller,
 * new limits restart its search, everything else keeps its state.
 */
static void
sync_config (GstAutoexposure * self)
{
  AeStream *st = self->stream;
  AeConfig *c = self->config;

  GST_OBJECT_LOCK (self);
  if (c->generation == st->seen_generation) {
    GST_OBJECT_UNLOCK (self);
    return;
  }
  st->seen_generation = c->generation;
  const GstAutoexposureAlgorithm algorithm = c->algorithm;
  const GstAutoexposureAutofocus autofocus = c->autofocus;
  st->probe_frames = c->probe_frames;
  st->probe_budget = c->probe_budget;
  GstStructure *params = c->parameters ? gst_structure_copy (c->parameters) : NULL;
  const gboolean limits_changed = st->user_limits != c->limits
      || st->limit_to_frame_period != c->limit_to_frame_period;
  st->target = c->target;
  st->message_interval = c->message_interval;
  st->bit_depth = c->bit_depth;
  st->detection_timeout = c->detection_timeout;
  st->user_limits = c->limits;
  st->limit_to_frame_period = c->limit_to_frame_period;
  if (st->loop.configured_delay () != c->control_delay)
    st->loop.set_control_delay (c->control_delay);
  if (c->has_roi) {
    st->metering.mode = ae::MeteringMode::Rectangle;
    st->metering.rect = c->roi;
  } else if (c->metering == GST_AUTOEXPOSURE_METERING_CENTRE_WEIGHTED) {
    st->metering.mode = ae::MeteringMode::CentreWeighted;
  } else {
    st->metering.mode = ae::MeteringMode::FullFrame;
  }
  const ae::ExposureSettings commanded = c->commanded;
  const guint crf_generation = c->crf_generation;
  const ae::CameraResponse response = c->response;
  GST_OBJECT_UNLOCK (self);

  const gboolean rebuild = !st->configured || algorithm != st->controller_algorithm
      || autofocus != st->controller_autofocus
      || !same_parameters (params, st->applied_parameters)
      || crf_generation != st->applied_crf_generation;
  if (rebuild) {
    make_controller (self, algorithm, autofocus, params);
    if (st->controller)
      st->controller->set_response (response);
    st->applied_crf_generation = crf_generation;
  }
  if (params)
    gst_structure_free (params);
  if (rebuild || limits_changed) {
    update_limits (self);
    configure_controller (self, commanded);
  } else if (st->controller) {
    st->controller->set_target (st->target);
  }
  if (st->controller)
    st->controller->set_probe_budget (st->probe_budget);
  st->configured = TRUE;
}

static gboolean
gst_autoexposure_start (GstBaseTransform * trans)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (trans);
  AeStream *st = self->stream;

  GST_OBJECT_LOCK (self);
  GstAutoexposureAlgorithm algorithm = self->config->algorithm;
  ae::ExposureSettings commanded = self->config->commanded;
  GST_OBJECT_UNLOCK (self);

  if (algorithm != GST_AUTOEXPOSURE_ALGORITHM_OFF) {
    std::string why;
    if (!new_controller (algorithm, GST_AUTOEXPOSURE_AUTOFOCUS_NONE, &why)) {
      GST_ELEMENT_ERROR (self, LIBRARY, SETTINGS, ("Cannot start: %s", why.c_str ()),
          ("algorithm=%s", ae::algorithm_name (to_core_algorithm (algorithm))));
      return FALSE;
    }
  }

  reset_stream (st);
  self->detections->clear ();
  self->rig->start (GST_ELEMENT (self));
  st->loop.command (commanded);
  self->config->settings_warnings.post_pending (GST_ELEMENT (self));
  return TRUE;
}

static gboolean
gst_autoexposure_stop (GstBaseTransform * trans)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (trans);
  self->rig->leave ("stopped");
  self->actuator->detach ();
  reset_stream (self->stream);
  self->detections->clear ();
  return TRUE;
}

/* Lets go of the camera driven; the next buffer looks for one again. */
static void
forget_source (GstAutoexposure * self, const char *why)
{
  GST_INFO_OBJECT (self, "%s; looking for the camera again", why);
  self->actuator->detach ();
  AeStream *st = self->stream;
  st->attach_tried = FALSE;
  st->loop.stop ();
  st->have_camera_bounds = FALSE;
  update_limits (self);
}

/*
 * A new stream may come from a new camera: a source replaced while PLAYING
 * sends its own stream-start. The one found upstream (neither 'source' nor
 * 'source-name' set) is then looked for again with the next buffer, rather
 * than the removed camera driven (and kept alive) for the rest of the run.
 */
static gboolean
gst_autoexposure_sink_event (GstBaseTransform * trans, GstEvent * event)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (trans);
  if (GST_EVENT_TYPE (event) == GST_EVENT_STREAM_START && self->stream->attach_tried) {
    GST_OBJECT_LOCK (self);
    const gboolean found_upstream = self->config->source == NULL
        && self->config->source_name.empty ();
    const std::string exposure_name = self->config->drive.exposure;
    GST_OBJECT_UNLOCK (self);
    if (found_upstream && self->actuator->source_replaced (GST_ELEMENT (self), exposure_name))
      forget_source (self, "the camera upstream changed");
  }
  return GST_BASE_TRANSFORM_CLASS (gst_autoexposure_parent_class)->sink_event (trans, event);
}

/* Detections from a downstream detector; called in the sender's thread. */
static gboolean
gst_autoexposure_src_event (GstBaseTransform * trans, GstEvent * event)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (trans);

  if (gst_ae_event_is_detections (event)) {
    GstAeDetections d;
    gchar *why = NULL;
    if (gst_ae_detections_event_parse (event, &d, &why)) {
      self->detections->update (d);
      gst_ae_detections_clear (&d);
    } else {
      if (self->detections->note_malformed ())
        GST_ELEMENT_WARNING (self, STREAM, DECODE,
            ("Ignoring a malformed " GST_AE_DETECTIONS_EVENT_NAME " event: %s. Later ones are "
                "ignored without a warning.", why), (NULL));
      else
        GST_DEBUG_OBJECT (self, "ignoring a malformed detections event: %s", why);
      g_free (why);
    }
    /* Elements further upstream may want the boxes too; they are ours either way. */
    GST_BASE_TRANSFORM_CLASS (gst_autoexposure_parent_class)->src_event (trans, event);
    return TRUE;
  }
  return GST_BASE_TRANSFORM_CLASS (gst_autoexposure_parent_class)->src_event (trans, event);
}

static gboolean
gst_autoexposure_set_caps (GstBaseTransform * trans, GstCaps * incaps, GstCaps * outcaps)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (trans);
  AeStream *st = self->stream;
  std::string why;
  (void) outcaps;

  const gboolean had_layout = st->have_layout;
  if (!ae_frame_layout_from_caps (incaps, &st->layout, &why)) {
    GST_ELEMENT_ERROR (self, STREAM, FORMAT, ("Unsupported input: %s", why.c_str ()),
        ("supported formats: %s", AE_SUPPORTED_FORMATS_TEXT));
    return FALSE;
  }
  st->have_layout = TRUE;
  update_limits (self);
  /* New caps, new view: the rig goes on without it until its next frame. */
  if (had_layout)
    self->rig->leave ("its caps changed");
  return TRUE;
}

/* The frame sides AE_SUPPORTED_CAPS allows. */
#define AE_MIN_FRAME_SIDE 2
#define AE_MAX_FRAME_SIDE 32768

/* TRUE when @caps would be metered but for their width or height (given
 * in *width, *height): the refusal should then name the size, not the
 * formats. */
static gboolean
size_is_the_problem (GstCaps * caps, gint * width, gint * height)
{
  if (caps == NULL || gst_caps_get_size (caps) != 1)
    return FALSE;
  const GstStructure *st = gst_caps_get_structure (caps, 0);
  if (!gst_structure_get_int (st, "width", width) || !gst_structure_get_int (st, "height", height))
    return FALSE;
  if (*width >= AE_MIN_FRAME_SIDE && *width <= AE_MAX_FRAME_SIDE
      && *height >= AE_MIN_FRAME_SIDE && *height <= AE_MAX_FRAME_SIDE)
    return FALSE;
  GstCaps *sized = gst_caps_copy (caps);
  gst_caps_set_simple (sized, "width", G_TYPE_INT, AE_MIN_FRAME_SIDE, "height", G_TYPE_INT,
      AE_MIN_FRAME_SIDE, NULL);
  GstCaps *supported = gst_caps_from_string (AE_SUPPORTED_CAPS);
  const gboolean fits = gst_caps_can_intersect (sized, supported);
  gst_caps_unref (supported);
  gst_caps_unref (sized);
  return fits;
}

static gboolean
gst_autoexposure_accept_caps (GstBaseTransform * trans, GstPadDirection direction,
    GstCaps * caps)
{
  gboolean ok = GST_BASE_TRANSFORM_CLASS (gst_autoexposure_parent_class)->accept_caps (trans,
      direction, caps);
  if (!ok && direction == GST_PAD_SINK) {
    gchar *s = gst_caps_to_string (caps);
    gint width = 0, height = 0;
    if (size_is_the_problem (caps, &width, &height))
      GST_ELEMENT_WARNING (trans, STREAM, FORMAT,
          ("autoexposure cannot meter %s: a %dx%d frame is outside the sizes metered, "
              "%d..%d pixels in width and in height", s, width, height, AE_MIN_FRAME_SIDE,
              AE_MAX_FRAME_SIDE), (NULL));
    else
      GST_ELEMENT_WARNING (trans, STREAM, FORMAT,
          ("autoexposure cannot meter %s; supported formats: %s", s,
              AE_SUPPORTED_FORMATS_TEXT), (NULL));
    g_free (s);
  }
  return ok;
}

/* A setting the application made (algorithm=off: the manual setting) is
 * paired with frames like any request. */
static void
record_application_command (GstAutoexposure * self)
{
  AeStream *st = self->stream;
  GST_OBJECT_LOCK (self);
  const guint gen = self->config->command_generation;
  const ae::ExposureSettings commanded = self->config->commanded;
  GST_OBJECT_UNLOCK (self);
  if (gen == st->seen_command_generation)
    return;
  st->seen_command_generation = gen;
  st->loop.command (commanded);
}

/* First buffer: find the camera, bind to it and start the worker. An
 * element named by 'source-name' that is not there (yet) is looked for
 * again with every buffer. */
static void
attach_source (GstAutoexposure * self)
{
  AeStream *st = self->stream;
  st->attach_tried = TRUE;

  GST_OBJECT_LOCK (self);
  GstElement *source = self->config->source ?
      GST_ELEMENT (gst_object_ref (self->config->source)) : NULL;
  std::string source_name = self->config->source_name;
  AeDriveNames names = self->config->drive;
  const gboolean restore = self->config->restore_on_stop;
  GST_OBJECT_UNLOCK (self);

  const gboolean by_name = source == NULL && !source_name.empty ();
  if (by_name) {
    GstObject *parent = gst_object_get_parent (GST_OBJECT (self));
    if (parent && GST_IS_BIN (parent))
      source = gst_bin_get_by_name_recurse_up (GST_BIN (parent), source_name.c_str ());
    if (parent)
      gst_object_unref (parent);
    if (source == NULL) {
      st->attach_tried = FALSE;
      if (!st->warned_no_source)
        GST_ELEMENT_WARNING (self, RESOURCE, NOT_FOUND,
            ("No element named '%s' to drive; frames pass through unchanged until one is "
                "added.", ae_quoted_input (source_name.c_str ()).c_str ()), (NULL));
      st->warned_no_source = TRUE;
      return;
    }
  }
  if (source == GST_ELEMENT (self)) {
    gst_object_unref (source);
    GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
        ("'%s' names this autoexposure element itself, which has no camera to drive; name "
            "the camera instead. Frames pass through unchanged.",
            by_name ? ae_quoted_input (source_name.c_str ()).c_str () : "source"), (NULL));
    return;
  }
  st->warned_no_source = FALSE;
  st->source_by_name = by_name;

  std::string why;
  gboolean ok = self->actuator->attach (GST_ELEMENT (self), source, names, restore, &why);
  if (source)
    gst_object_unref (source);
  if (!ok) {
    GST_ELEMENT_WARNING (self, RESOURCE, NOT_FOUND,
        ("Nothing to drive: %s. Frames pass through unchanged.",
            ae_printable_text (why).c_str ()), (NULL));
    return;
  }
  GST_INFO_OBJECT (self, "driving %s", self->actuator->description ().c_str ());

  /* A source that is not live renders as fast as it is pulled: without
   * waiting for the writes it would race ahead of them, and probes would
   * land frames late, or be overwritten before any frame had them. */
  GstQuery *q = gst_query_new_latency ();
  gboolean live = TRUE;
  if (gst_pad_peer_query (GST_BASE_TRANSFORM_SINK_PAD (self), q))
    gst_query_parse_latency (q, &live, NULL, NULL);
  gst_query_unref (q);
  st->source_live = live;
  GST_INFO_OBJECT (self, "the source is %slive", live ? "" : "not ");
}

/* Writes @req to the camera; a source that is not live waits for it. */
static void
submit_request (GstAutoexposure * self, const ae::ExposureSettings & req)
{
  AeStream *st = self->stream;
  self->actuator->submit (req);
  st->last_submitted = req;
  st->submitted_any = TRUE;
  if (!st->source_live && !self->actuator->wait_written (G_USEC_PER_SEC)
      && !st->warned_slow_write) {
    st->warned_slow_write = TRUE;
    GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
        ("Writing the camera's settings took over a second; the source is not live, so "
            "frames go on meanwhile and may be taken with older settings."), (NULL));
  }
}

/* The worker has read the camera: adopt its bounds and its current settings. */
static void
adopt_source_state (GstAutoexposure * self, const AeSourceState & s)
{
  AeStream *st = self->stream;

  GST_OBJECT_LOCK (self);
  ae::ExposureSettings start = self->config->commanded;
  if (!self->config->exposure_set && s.has_current_exposure)
    start.exposure_us = s.current.exposure_us;
  if (!self->config->gain_set && s.has_current_gain)
    start.gain_db = s.current.gain_db;
  if (!self->config->focus_set && s.has_current_focus)
    start.focus = s.current.focus;
  GST_OBJECT_UNLOCK (self);

  /* An axis nothing is bound to stays where it is: asking for gain that no
   * property carries would leave the loop short of its target. */
  ae::ExposureLimits bounds = s.bounds;
  if (!s.drives_exposure)
    bounds.exposure_min_us = bounds.exposure_max_us = start.exposure_us;
  if (!s.drives_gain)
    bounds.gain_min_db = bounds.gain_max_db = start.gain_db;
  if (!s.drives_focus)
    bounds.focus_min = bounds.focus_max = start.focus;

  st->have_camera_bounds = TRUE;
  st->camera_bounds = bounds;
  update_limits (self);

  /* Read back from the camera on every driven axis: no frame has to show it. */
  const ae::ExposureLimits &limits = st->loop.limits ();
  const ae::ExposureSettings clamped = limits.clamp (start);
  const gboolean camera_is_there =
      (!s.drives_exposure || (s.has_current_exposure
              && clamped.exposure_us == s.current.exposure_us))
      && (!s.drives_gain || (s.has_current_gain && clamped.gain_db == s.current.gain_db))
      && (!s.drives_focus || (s.has_current_focus && clamped.focus == s.current.focus));
  if (st->controller)
    st->controller->set_target (st->target);
  start = st->loop.start (start, camera_is_there);
  GST_INFO_OBJECT (self, "camera prepared: exposure %g..%g µs, gain %g..%g dB, start %g µs "
      "%g dB", limits.exposure_min_us, limits.exposure_max_us,
      limits.gain_min_db, limits.gain_max_db, start.exposure_us, start.gain_db);
  submit_request (self, start);
}

static void
post_message (GstAutoexposure * self, GstBuffer * buf, const ae::LoopStep & step,
    guint n_targets, guint64 process_ns)
{
  const ae::ExposureSettings & taken = step.taken_with;
  const ae::ControllerOutput & out = step.output;
  const ae::MeteringResult & m = step.meter;
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  AeStream *st = self->stream;
  guint64 rt = gst_segment_to_running_time (&trans->segment, GST_FORMAT_TIME,
      GST_BUFFER_PTS (buf));
  const char *algorithm = st->controller ? st->controller->name () : "off";
  const ae::ExposureSettings &req = out.has_request ? out.request : taken;

  GstStructure *s = gst_structure_new ("autoexposure",
      "running-time", G_TYPE_UINT64, rt,
      "frame", G_TYPE_UINT64, step.frame,
      "algorithm", G_TYPE_STRING, algorithm,
      "exposure", G_TYPE_DOUBLE, taken.exposure_us,
      "gain", G_TYPE_DOUBLE, taken.gain_db,
      "focus", G_TYPE_DOUBLE, taken.focus,
      "requested-exposure", G_TYPE_DOUBLE, req.exposure_us,
      "requested-gain", G_TYPE_DOUBLE, req.gain_db,
      "requested-focus", G_TYPE_DOUBLE, req.focus,
      "metric", G_TYPE_DOUBLE, out.metric,
      "mean", G_TYPE_DOUBLE, m.mean,
      "saturated", G_TYPE_DOUBLE, m.saturated_fraction,
      "state", G_TYPE_STRING, ae::controller_state_name (out.state),
      "targets", G_TYPE_UINT, n_targets,
      "probe", G_TYPE_BOOLEAN, (gboolean) out.probe,
      "probe-share", G_TYPE_DOUBLE, out.probe_share,
      "process-time", G_TYPE_UINT64, process_ns,
      "control-delay", G_TYPE_UINT, step.control_delay,
      "delay-source", G_TYPE_STRING, ae::delay_source_name (step.delay_source),
      "settled", G_TYPE_BOOLEAN, (gboolean) step.ran, NULL);
  self->rig->annotate (s);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_element (GST_OBJECT (self), s));
}

/* Hands the frame to the rig; its decision becomes the frame's request. */
static void
rig_step (GstAutoexposure * self, GstBuffer * buf, const ae::LoopInput & in,
    ae::LoopStep * step)
{
  AeStream *st = self->stream;
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  const GstClockTime rt = gst_segment_to_running_time (&trans->segment, GST_FORMAT_TIME,
      GST_BUFFER_PTS (buf));
  ae::RigFrame f;
  f.frame = step->frame;
  f.timestamp_ns = GST_CLOCK_TIME_IS_VALID (rt) ? (std::int64_t) rt : -1;
  if (st->have_layout && st->layout.fps_n > 0)
    f.period_ns = (std::int64_t) gst_util_uint64_scale (GST_SECOND, st->layout.fps_d,
        st->layout.fps_n);
  f.image = in.image;
  f.reported = in.reported;
  f.targets = in.targets;
  f.limits = st->loop.limits ();
  f.current = st->submitted_any ? st->last_submitted : step->taken_with;
  f.ready = st->loop.started ();
  self->rig->step (GST_ELEMENT (self), f, &step->output);
}

/* Properties a GstController drives take their value for this buffer's
 * stream time before it is metered. */
static void
gst_autoexposure_before_transform (GstBaseTransform * trans, GstBuffer * buf)
{
  const GstClockTime stream_time = gst_segment_to_stream_time (&trans->segment,
      GST_FORMAT_TIME, GST_BUFFER_PTS (buf));
  if (GST_CLOCK_TIME_IS_VALID (stream_time))
    gst_object_sync_values (GST_OBJECT (trans), stream_time);
}

static GstFlowReturn
gst_autoexposure_transform_ip (GstBaseTransform * trans, GstBuffer * buf)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (trans);
  AeStream *st = self->stream;
  struct timespec ts0;
  clock_gettime (CLOCK_MONOTONIC, &ts0);

  sync_config (self);
  /* In a rig the rig's controller decides; this element's loop only meters. */
  const bool in_rig = self->rig->grouped ();
  if (in_rig) {
    self->rig->keep_controller (std::move (st->controller), st->target, st->probe_budget);
    st->loop.set_controller (nullptr);
  } else if (self->rig->holds_controller ()) {
    /* The group was cleared while streaming: alone again, from where the rig left it. */
    st->controller = self->rig->release_controller ();
    st->loop.set_controller (st->controller.get ());
    configure_controller (self, st->last_submitted);
  }
  record_application_command (self);
  if (st->attach_tried && st->source_by_name && self->actuator->source_removed ())
    forget_source (self, "the camera driven was removed from the pipeline");
  if (!st->attach_tried) {
    attach_source (self);
    if (!st->source_live && !self->actuator->wait_prepared (G_USEC_PER_SEC)
        && !st->warned_slow_write) {
      st->warned_slow_write = TRUE;
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
          ("Preparing the camera took over a second; the source is not live, so frames "
              "go on meanwhile, metered but not controlled."), (NULL));
    }
  }
  AeSourceState source_state;
  if (self->actuator->take_prepared (&source_state))
    adopt_source_state (self, source_state);

  /* The source's own word on what this frame was taken with wins. */
  GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta (buf);
  ae::ExposureSettings from_meta;
  gboolean trust_meta = meta && (meta->flags & GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
  if (trust_meta) {
    from_meta.exposure_us = meta->exposure_us;
    from_meta.gain_db = meta->gain_db;
    from_meta.focus = meta->focus;
  }
  int bit_depth = st->bit_depth ? (int) st->bit_depth :
      (meta && meta->bit_depth ? (int) meta->bit_depth : 16);

  ae::LoopInput in;
  in.reported = trust_meta ? &from_meta : nullptr;
  in.metering = &st->metering;
  ae::TargetList targets;
  ae::LoopStep step;
  GstMapInfo map;
  if (!gst_buffer_map (buf, &map, GST_MAP_READ)) {
    GST_ELEMENT_WARNING (self, STREAM, FAILED, ("Cannot read a buffer; it passes unmetered."),
        (NULL));
    st->loop.process (in);
    return GST_FLOW_OK;
  }
  ae::ImageView view = ae_image_view (&st->layout, buf, &map, bit_depth);
  if (!view.valid ()) {
    if (!st->warned_short_buffer)
      GST_ELEMENT_WARNING (self, STREAM, FORMAT,
          ("A buffer of %" G_GSIZE_FORMAT " bytes is too small for the negotiated caps; such "
              "buffers pass through unmetered.", map.size), (NULL));
    st->warned_short_buffer = TRUE;
  } else {
    const GstClockTime now = gst_segment_to_running_time (&trans->segment, GST_FORMAT_TIME,
        GST_BUFFER_PTS (buf));
    targets = self->detections->fresh (now, st->detection_timeout);
    ae::TargetList upstream_targets = targets_from_roi_metas (buf, st->layout.width,
        st->layout.height);
    targets.insert (targets.end (), upstream_targets.begin (), upstream_targets.end ());
    in.image = &view;
    in.targets = &targets;
  }
  /* Until the camera is prepared (loop.start ()) the loop only meters. */
  step = st->loop.process (in);
  if (in_rig)
    rig_step (self, buf, in, &step);
  gst_buffer_unmap (buf, &map);
  if (!step.warning.empty ())
    GST_ELEMENT_WARNING (self, LIBRARY, FAILED, ("%s", step.warning.c_str ()), (NULL));

  const ae::ControllerOutput &out = step.output;
  const ae::ExposureSettings &taken = step.taken_with;
  if (out.has_request) {
    const ae::ExposureSettings &req = out.request;
    /* A request the camera did not keep, or whose frames never came, is
     * made again, even unchanged. */
    if (!st->submitted_any || req != st->last_submitted || self->actuator->take_unconfirmed ()
        || step.rewrite)
      submit_request (self, req);
  }

  if (meta == NULL) {
    meta = gst_buffer_add_ae_frame_settings_meta (buf,
        taken.exposure_us, taken.gain_db, taken.focus, GST_AE_FRAME_SETTINGS_FLAG_NONE);
    if (meta && st->layout.format == ae::PixelFormat::Gray16)
      meta->bit_depth = bit_depth;
  }
  /* Taken at a probe setting: downstream may skip it (probe-frames). */
  if (meta && out.probe && st->probe_frames == GST_AUTOEXPOSURE_PROBE_FRAMES_MARK)
    meta->flags |= GST_AE_FRAME_SETTINGS_FLAG_PROBE;

  if (st->message_interval && step.frame % st->message_interval == 0) {
    struct timespec ts1;
    clock_gettime (CLOCK_MONOTONIC, &ts1);
    guint64 ns = (guint64) ((ts1.tv_sec - ts0.tv_sec) * 1000000000LL +
        (ts1.tv_nsec - ts0.tv_nsec));
    post_message (self, buf, step, (guint) targets.size (), ns);
  }
  if (out.probe && st->probe_frames == GST_AUTOEXPOSURE_PROBE_FRAMES_DROP)
    return GST_BASE_TRANSFORM_FLOW_DROPPED;
  return GST_FLOW_OK;
}

static void
gst_autoexposure_finalize (GObject * object)
{
  GstAutoexposure *self = GST_AUTOEXPOSURE (object);
  delete self->rig;
  delete self->actuator;
  delete self->detections;
  if (self->config->source)
    gst_object_unref (self->config->source);
  if (self->config->parameters)
    gst_structure_free (self->config->parameters);
  delete self->config;
  reset_stream (self->stream);
  delete self->stream;
  G_OBJECT_CLASS (gst_autoexposure_parent_class)->finalize (object);
}

static void
gst_autoexposure_init (GstAutoexposure * self)
{
  self->config = new AeConfig ();
  self->config->commanded.exposure_us = DEFAULT_EXPOSURE_US;
  self->config->limits.exposure_min_us = DEFAULT_EXPOSURE_MIN_US;
  self->config->limits.exposure_max_us = DEFAULT_EXPOSURE_MAX_US;
  self->config->limits.gain_min_db = DEFAULT_GAIN_MIN_DB;
  self->config->limits.gain_max_db = DEFAULT_GAIN_MAX_DB;
  self->config->limits.focus_min = -FOCUS_RANGE;
  self->config->limits.focus_max = FOCUS_RANGE;
  self->stream = new AeStream ();
  self->actuator = new SourceActuator ();
  self->rig = new RigMembership ();
  self->detections = new DetectionStore ();
  gst_base_transform_set_in_place (GST_BASE_TRANSFORM (self), TRUE);
  gst_base_transform_set_passthrough (GST_BASE_TRANSFORM (self), FALSE);
}

static void
gst_autoexposure_class_init (GstAutoexposureClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  const GParamFlags rw = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
      G_PARAM_EXPLICIT_NOTIFY);
  const GParamFlags rw_playing = (GParamFlags) (rw | GST_PARAM_MUTABLE_PLAYING);
  /* Numbers a GstController may drive over time (synced per buffer). */
  const GParamFlags rw_controllable = (GParamFlags) (rw_playing | GST_PARAM_CONTROLLABLE);

  gobject_class->set_property = gst_autoexposure_set_property;
  gobject_class->get_property = gst_autoexposure_get_property;
  gobject_class->finalize = gst_autoexposure_finalize;

  properties[PROP_ALGORITHM] = g_param_spec_enum ("algorithm", "Algorithm",
      "Exposure control method; particle-filter and sweep also drive focus (set "
      "focus-property) and take probe frames (see probe-frames)",
      GST_TYPE_AUTOEXPOSURE_ALGORITHM, DEFAULT_ALGORITHM, rw_playing);
  properties[PROP_SOURCE] = g_param_spec_object ("source", "Source",
      "Element to drive; NULL: the nearest upstream element with the exposure property",
      GST_TYPE_ELEMENT, (GParamFlags) (rw | GST_PARAM_MUTABLE_READY));
  properties[PROP_SOURCE_NAME] = g_param_spec_string ("source-name", "Source name",
      "Name of the element to drive, looked up in the pipeline (used when 'source' is NULL)",
      "", (GParamFlags) (rw | GST_PARAM_MUTABLE_READY));
  properties[PROP_EXPOSURE_PROPERTY] = g_param_spec_string ("exposure-property",
      "Exposure property",
      "Source property written with the exposure in µs ('a::b' reaches a child of a child "
      "proxy; v4l2src is driven through extra-controls); empty: exposure not driven",
      "exposure", (GParamFlags) (rw | GST_PARAM_MUTABLE_READY));
  properties[PROP_GAIN_PROPERTY] = g_param_spec_string ("gain-property", "Gain property",
      "Source property written with the gain, in gain-units (on v4l2src the V4L2 control of "
      "that name); empty: gain not driven", "gain", (GParamFlags) (rw | GST_PARAM_MUTABLE_READY));
  properties[PROP_FOCUS_PROPERTY] = g_param_spec_string ("focus-property", "Focus property",
      "Source property written with the focus position (on v4l2src the V4L2 control of that "
      "name, focus_absolute); empty: focus not driven", "",
      (GParamFlags) (rw | GST_PARAM_MUTABLE_READY));
  properties[PROP_EXPOSURE] = g_param_spec_double ("exposure", "Exposure",
      "Commanded exposure time in µs, bound to the source; with algorithm=off the manual "
      "setting, otherwise the start value (default: the source's own)",
      0.001, 1e8, DEFAULT_EXPOSURE_US, rw_controllable);
  properties[PROP_GAIN] = g_param_spec_double ("gain", "Gain",
      "Commanded gain in dB (the source's own units with gain-units=raw), bound to the "
      "source; with algorithm=off the manual setting",
      -100.0, 100.0, 0.0, rw_controllable);
  properties[PROP_FOCUS] = g_param_spec_double ("focus", "Focus",
      "Commanded focus position (source units), bound to the source when focus-property is set",
      -FOCUS_RANGE, FOCUS_RANGE, 0.0, rw_controllable);
  properties[PROP_EXPOSURE_MIN] = g_param_spec_double ("exposure-min", "Exposure min",
      "Shortest exposure the controller may ask for, µs (also bounded by the camera)",
      0.001, 1e8, DEFAULT_EXPOSURE_MIN_US, rw_controllable);
  properties[PROP_EXPOSURE_MAX] = g_param_spec_double ("exposure-max", "Exposure max",
      "Longest exposure the controller may ask for, µs (also bounded by the camera and, with "
      "limit-to-frame-period, by the frame period); gain is added only beyond it",
      0.001, 1e8, DEFAULT_EXPOSURE_MAX_US, rw_controllable);
  properties[PROP_GAIN_MIN] = g_param_spec_double ("gain-min", "Gain min",
      "Lowest gain the controller may ask for, dB", -100.0, 100.0, DEFAULT_GAIN_MIN_DB,
      rw_controllable);
  properties[PROP_GAIN_MAX] = g_param_spec_double ("gain-max", "Gain max",
      "Highest gain the controller may ask for, dB", -100.0, 100.0, DEFAULT_GAIN_MAX_DB,
      rw_controllable);
  properties[PROP_FOCUS_MIN] = g_param_spec_double ("focus-min", "Focus min",
      "Lowest focus position the controller may ask for", -FOCUS_RANGE, FOCUS_RANGE,
      -FOCUS_RANGE, rw_controllable);
  properties[PROP_FOCUS_MAX] = g_param_spec_double ("focus-max", "Focus max",
      "Highest focus position the controller may ask for", -FOCUS_RANGE, FOCUS_RANGE,
      FOCUS_RANGE, rw_controllable);
  properties[PROP_FLICKER_PERIOD] = g_param_spec_double ("flicker-period", "Flicker period",
      "Mains flicker period in µs (10000 at 50 Hz, 8333 at 60 Hz): shutters longer than it "
      "are whole multiples of it; 0: off", 0.0, 1e6, 0.0, rw_controllable);
  properties[PROP_LIMIT_TO_FRAME_PERIOD] = g_param_spec_boolean ("limit-to-frame-period",
      "Limit to frame period",
      "Never ask for an exposure longer than one frame period of the negotiated framerate",
      TRUE, rw_playing);
  properties[PROP_TARGET] = g_param_spec_double ("target", "Target",
      "Mean brightness wanted by the mean methods, fraction 0..1 of the output range",
      0.0, 1.0, DEFAULT_TARGET, rw_controllable);
  properties[PROP_METERING] = g_param_spec_enum ("metering", "Metering",
      "Weighting of the frame for the mean (ignored while roi is set)",
      GST_TYPE_AUTOEXPOSURE_METERING, GST_AUTOEXPOSURE_METERING_FRAME, rw_playing);
  properties[PROP_ROI] = g_param_spec_string ("roi", "Region of interest",
      "Meter only this rectangle, \"x,y,width,height\" in fractions of the frame "
      "(e.g. 0.25,0.25,0.5,0.5); empty: use 'metering'", "", rw_playing);
  properties[PROP_CONTROL_DELAY] = g_param_spec_uint ("control-delay", "Control delay",
      "Frames between a request and the first frame taken with it, for sources that do not "
      "attach a frame-settings meta (1: the next frame); 0: measure it from the frames' "
      "response to the requests, and keep checking it", 0, 16, DEFAULT_CONTROL_DELAY,
      rw_playing);
  properties[PROP_MESSAGE_INTERVAL] = g_param_spec_uint ("message-interval",
      "Message interval", "Post an 'autoexposure' element message every N frames; 0: never",
      0, G_MAXUINT, DEFAULT_MESSAGE_INTERVAL, rw_playing);
  properties[PROP_PARAMETERS] = g_param_spec_boxed ("parameters", "Parameters",
      "Algorithm tuning as a structure, e.g. \"mean,damping=0.5,dead-band=0.03\" "
      "(see docs/elements.md); unknown fields or values out of range are rejected",
      GST_TYPE_STRUCTURE, rw_playing);
  properties[PROP_BIT_DEPTH] = g_param_spec_uint ("bit-depth", "Bit depth",
      "Significant bits of GRAY16_LE samples; 0: from the frame-settings meta, else 16",
      0, 16, 0, rw_playing);
  properties[PROP_CRF_FILE] = g_param_spec_string ("crf-file", "Camera response",
      "Inverse camera response for the methods that differentiate through it "
      "(gradient-ascent): a response file (docs/camera-response.md, made by ae-calibrate) or "
      "builtin:linear|gamma|srgb|default; empty: builtin:default (linear)", "", rw_playing);
  properties[PROP_DETECTION_TIMEOUT] = g_param_spec_uint64 ("detection-timeout",
      "Detection timeout",
      "Targets reported by a downstream detector (autoexposure-detections events) are "
      "dropped when older than this, ns of running time", 0, G_MAXUINT64,
      DEFAULT_DETECTION_TIMEOUT, rw_playing);
  properties[PROP_PROBE_FRAMES] = g_param_spec_enum ("probe-frames", "Probe frames",
      "Frames taken at a setting a search tries rather than its current estimate "
      "(particle-filter, sweep): pass them as they are, mark them with the PROBE flag of "
      "their frame-settings meta, or drop them. The message's 'probe' field says it "
      "in every mode", GST_TYPE_AUTOEXPOSURE_PROBE_FRAMES, DEFAULT_PROBE_FRAMES, rw_playing);
  properties[PROP_AUTOFOCUS] = g_param_spec_enum ("autofocus", "Autofocus",
      "contrast: hill-climb the focus (focus-property) on the frames' contrast while the "
      "algorithm drives exposure and gain; ignored with a warning for algorithms that "
      "search focus themselves (particle-filter, sweep). Its tunables (af-*) go into "
      "'parameters'", GST_TYPE_AUTOEXPOSURE_AUTOFOCUS, DEFAULT_AUTOFOCUS, rw_playing);
  properties[PROP_RESTORE_ON_STOP] = g_param_spec_boolean ("restore-on-stop",
      "Restore on stop",
      "When the element stops (or lets go of a camera), write back the exposure, gain and "
      "focus the source had when it was first driven. The source's own auto modes "
      "(exposure-auto, gain-auto, v4l2 auto_exposure), turned off while driving, are put "
      "back either way", DEFAULT_RESTORE_ON_STOP, rw_playing);
  properties[PROP_PROBE_BUDGET] = g_param_spec_double ("probe-budget", "Probe budget",
      "The largest share of frames particle-filter and sweep may spend on probes over a "
      "sliding window of 100 frames (parameter budget-frames); a round takes longer "
      "instead, the first full scan is exempt. Below 1 the particle filter also stops "
      "probing on a still scene until the held frames change. 1: every frame may be a "
      "probe (paper 000's experiment)", 0.0, 1.0, DEFAULT_PROBE_BUDGET, rw_playing);
  properties[PROP_GAIN_UNITS] = g_param_spec_enum ("gain-units", "Gain units",
      "What the source's gain property counts in; the controllers compute in dB and the "
      "element converts when it writes and reads the source. auto: raw for v4l2src (a V4L2 "
      "control's own units) and for aravissrc cameras with only GainRaw, dB otherwise",
      GST_TYPE_AUTOEXPOSURE_GAIN_UNITS, GST_AUTOEXPOSURE_GAIN_UNITS_AUTO,
      (GParamFlags) (rw | GST_PARAM_MUTABLE_READY));
  properties[PROP_GROUP] = g_param_spec_string ("group", "Group",
      "Rig name: every autoexposure element of the process with the same group makes one "
      "decision per frame instant for all their cameras (a stereo pair, a multi-camera head), "
      "the first one's algorithm deciding on all their frames within the intersection of "
      "their limits; empty: this camera alone", "", rw_playing);
  properties[PROP_EXPOSURE_OFFSET] = g_param_spec_double ("exposure-offset",
      "Exposure offset",
      "In a group: this camera's shutter is the rig's times 2^offset (EV), for a camera of "
      "another sensitivity (a mono and a colour sensor)", -16.0, 16.0, 0.0, rw_playing);
  g_object_class_install_properties (gobject_class, N_PROPERTIES, properties);

  gst_element_class_set_static_metadata (element_class, "Auto exposure",
      "Filter/Analyzer/Video",
      "Drives a camera source's exposure, gain and focus from what each frame shows",
      "autoexposure developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_autoexposure_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_autoexposure_stop);
  trans_class->set_caps = GST_DEBUG_FUNCPTR (gst_autoexposure_set_caps);
  trans_class->accept_caps = GST_DEBUG_FUNCPTR (gst_autoexposure_accept_caps);
  trans_class->before_transform = GST_DEBUG_FUNCPTR (gst_autoexposure_before_transform);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_autoexposure_transform_ip);
  trans_class->src_event = GST_DEBUG_FUNCPTR (gst_autoexposure_src_event);
  trans_class->sink_event = GST_DEBUG_FUNCPTR (gst_autoexposure_sink_event);

  gst_type_mark_as_plugin_api (GST_TYPE_AUTOEXPOSURE_ALGORITHM, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_AUTOEXPOSURE_METERING, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_AUTOEXPOSURE_PROBE_FRAMES, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_AUTOEXPOSURE_AUTOFOCUS, (GstPluginAPIFlags) 0);
  gst_type_mark_as_plugin_api (GST_TYPE_AUTOEXPOSURE_GAIN_UNITS, (GstPluginAPIFlags) 0);
}
