/* SPDX-License-Identifier: LGPL-2.1-or-later */
/**
 * SECTION:element-hdrsimsrc
 * @title: hdrsimsrc
 *
 * A simulated camera looking at a high-dynamic-range scene. Each frame is
 * rendered from scene radiance through a camera model: exposure time,
 * analogue gain, shot and read noise, full-well saturation, ADC bit depth,
 * a response curve and defocus blur. The settings take effect after
 * #GstHdrSimSrc:control-delay frames, like a real sensor's, and every buffer
 * carries a #GstAeFrameSettingsMeta saying what it was really taken with.
 * It can also misbehave like a real camera: #GstHdrSimSrc:report-settings
 * off attaches no meta (like aravissrc and v4l2src), and
 * #GstHdrSimSrc:delay-jitter and #GstHdrSimSrc:write-drop make a setting
 * land a frame late or not at all, drawn from #GstHdrSimSrc:seed.
 *
 * The scene is #GstHdrSimSrc:scene — a radiance file (.exr, .hdr, .pfm) or
 * `builtin:default`, a procedural room with a bright window and a lamp
 * (more than 14 stops) that needs no files. #GstHdrSimSrc:illumination
 * scripts the light (a sunset, a lamp switched off, mains flicker) and
 * #GstHdrSimSrc:motion pans the view. `stack:DIR` replays a folder of real
 * bracketed images listed in DIR/exposures.txt (`stack-seq:DIR`: a sequence
 * of such folders, one per frame), as the real image nearest the requested
 * exposure × gain or, with #GstHdrSimSrc:stack-mode=merge, as a radiance map
 * merged from them and rendered through the camera model.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 hdrsimsrc ! videoconvert ! autovideosink
 * ]| The built-in room at 640x480, 30 fps, with the default exposure.
 * |[
 * gst-launch-1.0 hdrsimsrc illumination="sunset,frames=300,stops=8;step,layer=lamp,frame=150,factor=0" \
 *     ! autoexposure ! videoconvert ! autovideosink
 * ]| Daylight falls by 8 stops over 10 s while the lamp goes off half way;
 * autoexposure drives the simulated camera's exposure and gain.
 * |[
 * gst-launch-1.0 hdrsimsrc scene=Desk.exr motion="pan,speed=3" exposure=2000 \
 *     ! video/x-raw,format=GRAY16_LE,width=1280,height=720 ! fakesink
 * ]| A real HDR photograph, panned, as 12-bit samples in 16-bit words.
 * |[
 * gst-launch-1.0 hdrsimsrc scene=stack:desk-stack stack-mode=nearest ! autoexposure \
 *     ! videoconvert ! autovideosink
 * ]| autoexposure choosing among the real images of an exposure stack.
 * |[
 * gst-launch-1.0 hdrsimsrc case=test-focus ! autoexposure ! fakesink
 * ]| The test-focus case of the joint exposure and focus paper: a box
 * approaching from 1.9 m to 1.1 m over 100 frames. The lens focuses at
 * 1/z = #GstHdrSimSrc:focus dioptres and blurs each part of the scene by
 * its depth (#GstHdrSimSrc:scene-depth for radiance files).
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gsthdrsimsrc.h"

#include <exception>
#include <memory>
#include <string>

#include <gst/video/video.h>

#include "autoexposure/sim/box_script.h"
#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_window.h"
#include "autoexposure/sim/paper_cases.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/target_script.h"
#ifdef HAVE_APRILTAG
#include "autoexposure/tags/apriltag_pattern.h"
#endif
#include "autoexposure/sim/scene_source.h"
#include "autoexposure/sim/sensor_model.h"
#include "autoexposure/sim/setting_latency.h"
#include "gst/autoexposure/frame-settings-meta.h"
#include "enum_type.h"
#include "image_view_from_buffer.h"
#include "settings_warnings.h"
#include "store_changed.h"

namespace sim = autoexposure::sim;

GST_DEBUG_CATEGORY_STATIC (gst_hdr_sim_src_debug);
#define GST_CAT_DEFAULT gst_hdr_sim_src_debug

#define DEFAULT_SCENE ""
#define DEFAULT_EXPOSURE 10000.0
#define DEFAULT_GAIN 0.0
#define DEFAULT_FOCUS 0.5
#define DEFAULT_CONTROL_DELAY 1
#define DEFAULT_ILLUMINATION "constant"
#define DEFAULT_MOTION "none"
#define DEFAULT_TARGET "none"
#define DEFAULT_OBJECT "none"
#define DEFAULT_SCENE_DEPTH ""
#define DEFAULT_VIEW "0,0,1,1"
#define DEFAULT_CASE ""
#define DEFAULT_SEED 0
#define DEFAULT_BIT_DEPTH 12
#define DEFAULT_RESPONSE GST_HDR_SIM_SRC_RESPONSE_LINEAR
#define DEFAULT_FULL_WELL 10000.0
#define DEFAULT_READ_NOISE 5.0
#define DEFAULT_RADIANCE_SCALE sim::kDefaultRadianceScale
#define DEFAULT_IS_LIVE TRUE
#define DEFAULT_STACK_MODE GST_HDR_SIM_SRC_STACK_MODE_NEAREST
#define DEFAULT_CRF_FILE ""
#define DEFAULT_REPORT_SETTINGS TRUE
#define DEFAULT_DELAY_JITTER 0.0
#define DEFAULT_WRITE_DROP 0.0

#define DEFAULT_WIDTH 640
#define DEFAULT_HEIGHT 480
#define DEFAULT_FPS_N 30
#define DEFAULT_FPS_D 1

enum
{
  PROP_0,
  PROP_SCENE,
  PROP_EXPOSURE,
  PROP_GAIN,
  PROP_FOCUS,
  PROP_CONTROL_DELAY,
  PROP_ILLUMINATION,
  PROP_MOTION,
  PROP_SEED,
  PROP_BIT_DEPTH,
  PROP_RESPONSE,
  PROP_FULL_WELL,
  PROP_READ_NOISE,
  PROP_RADIANCE_SCALE,
  PROP_IS_LIVE,
  PROP_TARGET,
  PROP_STACK_MODE,
  PROP_CRF_FILE,
  PROP_SCENE_DEPTH,
  PROP_OBJECT,
  PROP_CASE,
  PROP_GROUND_TRUTH_LINES,
  PROP_REPORT_SETTINGS,
  PROP_DELAY_JITTER,
  PROP_WRITE_DROP,
  PROP_VIEW,
  N_PROPERTIES
};

static GParamSpec *properties[N_PROPERTIES];

/* The target property: its script and the pattern it draws, loaded when set
 * so an unknown id is refused at once. */
struct SimTarget
{
  sim::TargetScript script;
  sim::TargetPattern pattern;

  static bool parse (const std::string & text, SimTarget * out, std::string * error)
  {
    SimTarget t;
    if (!sim::TargetScript::parse (text, &t.script, error))
      return false;
    if (t.script.active ()) {
#ifdef HAVE_APRILTAG
      if (!autoexposure::tags::apriltag_pattern (t.script.family (), t.script.id (),
              &t.pattern, error))
        return false;
#else
      *error = "this build has no AprilTag library to draw tags with";
      return false;
#endif
    }
    *out = t;
    return true;
  }
};

/* C++ members, kept out of the zero-initialised GObject instance. */
struct HdrSimState
{
  /* Parsed scripts; replaced whole under the object lock. */
  std::shared_ptr<const sim::IlluminationScript> illumination =
      std::make_shared<sim::IlluminationScript> ();
  std::shared_ptr<const sim::MotionPath> motion =
      std::make_shared<sim::MotionPath> ();
  std::shared_ptr<const SimTarget> target = std::make_shared<SimTarget> ();
  std::shared_ptr<const sim::BoxScript> object =
      std::make_shared<sim::BoxScript> ();

  /* Rejected property values, kept until there is a bus. */
  SettingsWarnings settings_warnings;

  /* Streaming thread only. */
  std::unique_ptr<sim::FrameRenderer> renderer;
  std::shared_ptr<const sim::IlluminationScript> applied_illumination;
  std::shared_ptr<const SimTarget> applied_target;
  sim::SettingLatency latency;
  guint64 setting_writes_seen = 0;
  bool warned_layout = false;
};

struct _GstHdrSimSrc
{
  GstPushSrc parent;

  /* Properties, guarded by the object lock. */
  gchar *scene;
  gdouble exposure_us;
  gdouble gain_db;
  gdouble focus;
  guint control_delay;
  gchar *illumination;
  gchar *motion;
  gchar *target;
  guint seed;
  gint bit_depth;
  GstHdrSimSrcResponse response;
  gdouble full_well_e;
  gdouble read_noise_e;
  gdouble radiance_scale;
  GstHdrSimSrcStackMode stack_mode;
  gchar *crf_file;
  gchar *scene_depth;
  autoexposure::NormalizedRect view;
  gchar *object;
  gchar *paper_case;
  gboolean ground_truth_lines;
  gboolean report_settings;
  gdouble delay_jitter;
  gdouble write_drop;
  guint64 setting_writes;       /* exposure, gain and focus sets, changed or not */

  /* Streaming state. */
  GstVideoInfo info;
  guint64 n_frames;
  GstClockTime first_pts;       /* running time of frame 0, live mode */

  /* Under the object lock: the pending clock wait, and unlock(). */
  GstClockID clock_id;
  gboolean flushing;

  HdrSimState *state;
};

#define VIDEO_CAPS \
  "video/x-raw, format = (string) { GRAY8, GRAY16_LE, BGR }, " \
  "width = (int) [ 16, 4096 ], height = (int) [ 16, 4096 ], " \
  "framerate = (fraction) [ 1/1000, 1000/1 ]"

static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (VIDEO_CAPS));

#define gst_hdr_sim_src_parent_class parent_class
G_DEFINE_TYPE_WITH_CODE (GstHdrSimSrc, gst_hdr_sim_src, GST_TYPE_PUSH_SRC,
    GST_DEBUG_CATEGORY_INIT (gst_hdr_sim_src_debug, "hdrsimsrc", 0,
        "Simulated HDR camera"));
GST_ELEMENT_REGISTER_DEFINE (hdrsimsrc, "hdrsimsrc", GST_RANK_NONE,
    GST_TYPE_HDR_SIM_SRC);

GType
gst_hdr_sim_src_response_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_HDR_SIM_SRC_RESPONSE_LINEAR, "Linear: code proportional to light",
        "linear"},
    {GST_HDR_SIM_SRC_RESPONSE_GAMMA, "Gamma 1/2.2", "gamma"},
    {GST_HDR_SIM_SRC_RESPONSE_SRGB, "sRGB transfer curve", "srgb"},
    {0, NULL, NULL},
  };

  return ae_enum_type_once (&type, "GstHdrSimSrcResponse", values);
}

GType
gst_hdr_sim_src_stack_mode_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_HDR_SIM_SRC_STACK_MODE_NEAREST,
        "The real image nearest the requested exposure x gain", "nearest"},
    {GST_HDR_SIM_SRC_STACK_MODE_MERGE,
        "A radiance map merged from the stack, through the camera model",
        "merge"},
    {0, NULL, NULL},
  };

  return ae_enum_type_once (&type, "GstHdrSimSrcStackMode", values);
}

static sim::ResponseCurve
to_response_curve (GstHdrSimSrcResponse r)
{
  switch (r) {
    case GST_HDR_SIM_SRC_RESPONSE_GAMMA:
      return sim::ResponseCurve::Gamma;
    case GST_HDR_SIM_SRC_RESPONSE_SRGB:
      return sim::ResponseCurve::Srgb;
    default:
      return sim::ResponseCurve::Linear;
  }
}

/* Frame n's time from the frame rate, exact for any n. */
static GstClockTime
frames_to_time (const GstVideoInfo * info, guint64 n)
{
  return gst_util_uint64_scale (n, GST_VIDEO_INFO_FPS_D (info) * GST_SECOND,
      GST_VIDEO_INFO_FPS_N (info));
}

/* Stores a property under the object lock; TRUE when it changed (the caller
 * notifies). */
template < typename T > static gboolean
set_locked (GstHdrSimSrc * self, T * field, T v)
{
  gboolean changed;

  GST_OBJECT_LOCK (self);
  changed = store_changed (field, v);
  GST_OBJECT_UNLOCK (self);
  return changed;
}

/* Exposure, gain or focus: every set counts as a write, changed or not. */
static gboolean
set_setting (GstHdrSimSrc * self, gdouble * field, gdouble v)
{
  GST_OBJECT_LOCK (self);
  const gboolean changed = store_changed (field, v);
  self->setting_writes++;
  GST_OBJECT_UNLOCK (self);
  return changed;
}

/* gst-launch sets properties before there is a bus: the warning is then
 * kept and posted at start (gst/settings_warnings.h). */
static void
warn_settings (GstHdrSimSrc * self, const std::string & text)
{
  GST_WARNING_OBJECT (self, "%s", ae_printable_text (text).c_str ());
  self->state->settings_warnings.warn (GST_ELEMENT (self), GST_RESOURCE_ERROR,
      GST_RESOURCE_ERROR_SETTINGS, text);
}

/*
 * Parses a script property; a bad one is reported and the old script kept,
 * so a typo never silently changes what the camera does.
 */
template < typename Script > static gboolean
set_script (GstHdrSimSrc * self, const GValue * value, const char *what,
    const char *default_text, gchar ** text_field,
    std::shared_ptr < const Script > *script_field)
{
  const gchar *text = g_value_get_string (value);
  std::string error;
  auto parsed = std::make_shared < Script > ();

  if (!text)
    text = default_text;
  try {
    if (!Script::parse (text, parsed.get (), &error)) {
      warn_settings (self, std::string ("Invalid ") + what + " \"" + ae_quoted_input (text) +
          "\": " + error + "; keeping the previous one");
      return FALSE;
    }
  } catch (const std::exception & e) {
    warn_settings (self, std::string ("Invalid ") + what + " \"" + ae_quoted_input (text) +
        "\": " + e.what () + "; keeping the previous one");
    return FALSE;
  }

  GST_OBJECT_LOCK (self);
  gboolean changed = g_strcmp0 (*text_field, text) != 0;
  g_free (*text_field);
  *text_field = g_strdup (text);
  *script_field = std::move (parsed);
  GST_OBJECT_UNLOCK (self);
  GST_DEBUG_OBJECT (self, "%s set to \"%s\"", what, text);
  return changed;
}

/*
 * A case of paper 000 sets scene, illumination, motion, object and
 * num-buffers (100) together; properties set after it override them. An
 * unknown name is reported and nothing changes.
 */
static gboolean
gst_hdr_sim_src_set_case (GstHdrSimSrc * self, const gchar * name)
{
  const sim::PaperCase *c = NULL;

  if (name && *name) {
    c = sim::find_paper_case (name);
    if (!c) {
      warn_settings (self, std::string ("Unknown case \"") + ae_quoted_input (name) + "\" (" +
          sim::paper_case_names () + "); keeping the current settings");
      return FALSE;
    }
  }
  GST_OBJECT_LOCK (self);
  gboolean changed = g_strcmp0 (self->paper_case, name) != 0;
  g_free (self->paper_case);
  self->paper_case = g_strdup (name);
  GST_OBJECT_UNLOCK (self);
  if (c) {
    g_object_set (self, "scene", c->scene.c_str (), "illumination",
        c->illumination.c_str (), "motion", c->motion.c_str (), "object",
        c->object.c_str (), "num-buffers", c->frames, NULL);
    GST_INFO_OBJECT (self, "case %s: %s", c->name.c_str (),
        c->description.c_str ());
  }
  return changed;
}

static void
gst_hdr_sim_src_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (object);
  gboolean changed = FALSE;

  switch (prop_id) {
    case PROP_SCENE:
      GST_OBJECT_LOCK (self);
      changed = g_strcmp0 (self->scene, g_value_get_string (value)) != 0;
      g_free (self->scene);
      self->scene = g_value_dup_string (value);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_EXPOSURE:
      changed = set_setting (self, &self->exposure_us, g_value_get_double (value));
      break;
    case PROP_GAIN:
      changed = set_setting (self, &self->gain_db, g_value_get_double (value));
      break;
    case PROP_FOCUS:
      changed = set_setting (self, &self->focus, g_value_get_double (value));
      break;
    case PROP_CONTROL_DELAY:
      changed = set_locked (self, &self->control_delay, g_value_get_uint (value));
      break;
    case PROP_ILLUMINATION:
      changed = set_script (self, value, "illumination script",
          DEFAULT_ILLUMINATION, &self->illumination, &self->state->illumination);
      break;
    case PROP_MOTION:
      changed = set_script (self, value, "motion", DEFAULT_MOTION,
          &self->motion, &self->state->motion);
      break;
    case PROP_TARGET:
      changed = set_script (self, value, "target", DEFAULT_TARGET,
          &self->target, &self->state->target);
      break;
    case PROP_OBJECT:
      changed = set_script (self, value, "object", DEFAULT_OBJECT,
          &self->object, &self->state->object);
      break;
    case PROP_SCENE_DEPTH:
      GST_OBJECT_LOCK (self);
      changed = g_strcmp0 (self->scene_depth, g_value_get_string (value)) != 0;
      g_free (self->scene_depth);
      self->scene_depth = g_value_dup_string (value);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_VIEW:{
      const gchar *text = g_value_get_string (value);
      autoexposure::NormalizedRect rect;
      std::string error;
      if (!autoexposure::NormalizedRect::parse (text ? text : DEFAULT_VIEW, &rect, &error)) {
        warn_settings (self, "view \"" + ae_quoted_input (text ? text : "") +
            "\" ignored: " + error);
        break;
      }
      GST_OBJECT_LOCK (self);
      changed = rect.to_string () != self->view.to_string ();
      self->view = rect;
      GST_OBJECT_UNLOCK (self);
      break;
    }
    case PROP_CASE:
      changed = gst_hdr_sim_src_set_case (self, g_value_get_string (value));
      break;
    case PROP_GROUND_TRUTH_LINES:
      changed = set_locked (self, &self->ground_truth_lines, g_value_get_boolean (value));
      break;
    case PROP_REPORT_SETTINGS:
      changed = set_locked (self, &self->report_settings, g_value_get_boolean (value));
      break;
    case PROP_DELAY_JITTER:
      changed = set_locked (self, &self->delay_jitter, g_value_get_double (value));
      break;
    case PROP_WRITE_DROP:
      changed = set_locked (self, &self->write_drop, g_value_get_double (value));
      break;
    case PROP_SEED:
      changed = set_locked (self, &self->seed, g_value_get_uint (value));
      break;
    case PROP_BIT_DEPTH:
      changed = set_locked (self, &self->bit_depth, g_value_get_int (value));
      break;
    case PROP_RESPONSE:
      changed = set_locked (self, &self->response,
          (GstHdrSimSrcResponse) g_value_get_enum (value));
      break;
    case PROP_STACK_MODE:
      changed = set_locked (self, &self->stack_mode,
          (GstHdrSimSrcStackMode) g_value_get_enum (value));
      break;
    case PROP_CRF_FILE:
      GST_OBJECT_LOCK (self);
      changed = g_strcmp0 (self->crf_file, g_value_get_string (value)) != 0;
      g_free (self->crf_file);
      self->crf_file = g_value_dup_string (value);
      GST_OBJECT_UNLOCK (self);
      break;
    case PROP_FULL_WELL:
      changed = set_locked (self, &self->full_well_e, g_value_get_double (value));
      break;
    case PROP_READ_NOISE:
      changed = set_locked (self, &self->read_noise_e, g_value_get_double (value));
      break;
    case PROP_RADIANCE_SCALE:
      changed = set_locked (self, &self->radiance_scale, g_value_get_double (value));
      break;
    case PROP_IS_LIVE:
      changed = gst_base_src_is_live (GST_BASE_SRC (self)) !=
          g_value_get_boolean (value);
      gst_base_src_set_live (GST_BASE_SRC (self), g_value_get_boolean (value));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      return;
  }

  if (changed)
    g_object_notify_by_pspec (object, pspec);
}

static void
gst_hdr_sim_src_get_property (GObject * object, guint prop_id,
    GValue * value, GParamSpec * pspec)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (object);

  if (prop_id == PROP_IS_LIVE) {
    g_value_set_boolean (value, gst_base_src_is_live (GST_BASE_SRC (self)));
    return;
  }

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_SCENE:
      g_value_set_string (value, self->scene);
      break;
    case PROP_EXPOSURE:
      g_value_set_double (value, self->exposure_us);
      break;
    case PROP_GAIN:
      g_value_set_double (value, self->gain_db);
      break;
    case PROP_FOCUS:
      g_value_set_double (value, self->focus);
      break;
    case PROP_CONTROL_DELAY:
      g_value_set_uint (value, self->control_delay);
      break;
    case PROP_ILLUMINATION:
      g_value_set_string (value, self->illumination);
      break;
    case PROP_MOTION:
      g_value_set_string (value, self->motion);
      break;
    case PROP_TARGET:
      g_value_set_string (value, self->target);
      break;
    case PROP_SEED:
      g_value_set_uint (value, self->seed);
      break;
    case PROP_BIT_DEPTH:
      g_value_set_int (value, self->bit_depth);
      break;
    case PROP_RESPONSE:
      g_value_set_enum (value, self->response);
      break;
    case PROP_STACK_MODE:
      g_value_set_enum (value, self->stack_mode);
      break;
    case PROP_CRF_FILE:
      g_value_set_string (value, self->crf_file);
      break;
    case PROP_SCENE_DEPTH:
      g_value_set_string (value, self->scene_depth);
      break;
    case PROP_VIEW:
      g_value_set_string (value, self->view.to_string ().c_str ());
      break;
    case PROP_OBJECT:
      g_value_set_string (value, self->object);
      break;
    case PROP_CASE:
      g_value_set_string (value, self->paper_case);
      break;
    case PROP_GROUND_TRUTH_LINES:
      g_value_set_boolean (value, self->ground_truth_lines);
      break;
    case PROP_REPORT_SETTINGS:
      g_value_set_boolean (value, self->report_settings);
      break;
    case PROP_DELAY_JITTER:
      g_value_set_double (value, self->delay_jitter);
      break;
    case PROP_WRITE_DROP:
      g_value_set_double (value, self->write_drop);
      break;
    case PROP_FULL_WELL:
      g_value_set_double (value, self->full_well_e);
      break;
    case PROP_READ_NOISE:
      g_value_set_double (value, self->read_noise_e);
      break;
    case PROP_RADIANCE_SCALE:
      g_value_set_double (value, self->radiance_scale);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
gst_hdr_sim_src_finalize (GObject * object)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (object);

  g_free (self->scene);
  g_free (self->crf_file);
  g_free (self->illumination);
  g_free (self->motion);
  g_free (self->target);
  g_free (self->scene_depth);
  g_free (self->object);
  g_free (self->paper_case);
  delete self->state;

  G_OBJECT_CLASS (parent_class)->finalize (object);
}

static GstCaps *
gst_hdr_sim_src_fixate (GstBaseSrc * src, GstCaps * caps)
{
  GstStructure *s;

  caps = gst_caps_truncate (gst_caps_make_writable (caps));
  s = gst_caps_get_structure (caps, 0);
  gst_structure_fixate_field_nearest_int (s, "width", DEFAULT_WIDTH);
  gst_structure_fixate_field_nearest_int (s, "height", DEFAULT_HEIGHT);
  gst_structure_fixate_field_nearest_fraction (s, "framerate", DEFAULT_FPS_N,
      DEFAULT_FPS_D);
  if (gst_structure_has_field (s, "pixel-aspect-ratio"))
    gst_structure_fixate_field_nearest_fraction (s, "pixel-aspect-ratio", 1, 1);
  /* Said, not left out: textoverlay after a compositor refuses caps without it. */
  if (gst_structure_has_field (s, "interlace-mode"))
    gst_structure_fixate_field_string (s, "interlace-mode", "progressive");
  else
    gst_structure_set (s, "interlace-mode", G_TYPE_STRING, "progressive", NULL);

  return GST_BASE_SRC_CLASS (parent_class)->fixate (src, caps);
}

static gboolean
gst_hdr_sim_src_set_caps (GstBaseSrc * src, GstCaps * caps)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (src);
  GstVideoInfo info;
  sim::FrameFormat format;

  if (!gst_video_info_from_caps (&info, caps) || GST_VIDEO_INFO_FPS_N (&info) <= 0) {
    GST_ERROR_OBJECT (self, "unusable caps %" GST_PTR_FORMAT, caps);
    return FALSE;
  }

  switch (GST_VIDEO_INFO_FORMAT (&info)) {
    case GST_VIDEO_FORMAT_GRAY8:
      format.format = sim::OutputFormat::Gray8;
      break;
    case GST_VIDEO_FORMAT_GRAY16_LE:
      format.format = sim::OutputFormat::Gray16;
      break;
    case GST_VIDEO_FORMAT_BGR:
      format.format = sim::OutputFormat::Bgr24;
      break;
    default:
      return FALSE;
  }
  format.width = GST_VIDEO_INFO_WIDTH (&info);
  format.height = GST_VIDEO_INFO_HEIGHT (&info);

  try {
    /* Resample the scene now: in live mode the first frame must be on time. */
    if (self->state->renderer) {
      self->state->renderer->set_format (format);
      self->state->renderer->prepare ();
    }
  } catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL),
        ("Could not configure the renderer: %s", e.what ()));
    return FALSE;
  }

  self->info = info;
  /* A new frame rate restarts the live cadence from the next frame. */
  self->first_pts = GST_CLOCK_TIME_NONE;
  GST_INFO_OBJECT (self, "negotiated %" GST_PTR_FORMAT, caps);
  return TRUE;
}

/* A video buffer pool, so frames are recycled rather than allocated each time. */
static gboolean
gst_hdr_sim_src_decide_allocation (GstBaseSrc * src, GstQuery * query)
{
  GstBufferPool *pool = NULL;
  GstStructure *config;
  GstCaps *caps;
  GstVideoInfo info;
  guint size, min = 0, max = 0;
  gboolean update = gst_query_get_n_allocation_pools (query) > 0;

  gst_query_parse_allocation (query, &caps, NULL);
  if (!caps || !gst_video_info_from_caps (&info, caps))
    return FALSE;

  if (update) {
    gst_query_parse_nth_allocation_pool (query, 0, &pool, &size, &min, &max);
    size = MAX (size, (guint) GST_VIDEO_INFO_SIZE (&info));
  } else {
    size = GST_VIDEO_INFO_SIZE (&info);
  }
  if (!pool)
    pool = gst_video_buffer_pool_new ();

  config = gst_buffer_pool_get_config (pool);
  gst_buffer_pool_config_set_params (config, caps, size, min, max);
  if (gst_query_find_allocation_meta (query, GST_VIDEO_META_API_TYPE, NULL))
    gst_buffer_pool_config_add_option (config,
        GST_BUFFER_POOL_OPTION_VIDEO_META);
  if (!gst_buffer_pool_set_config (pool, config)) {
    /* Pools may adjust the config; take what they propose if it still fits. */
    config = gst_buffer_pool_get_config (pool);
    if (!gst_buffer_pool_config_validate_params (config, caps, size, min, max)
        || !gst_buffer_pool_set_config (pool, config)) {
      GST_WARNING_OBJECT (src, "buffer pool refused its configuration");
      gst_object_unref (pool);
      return FALSE;
    }
  }

  if (update)
    gst_query_set_nth_allocation_pool (query, 0, pool, size, min, max);
  else
    gst_query_add_allocation_pool (query, pool, size, min, max);
  gst_object_unref (pool);

  return GST_BASE_SRC_CLASS (parent_class)->decide_allocation (src, query);
}

static GstFlowReturn
gst_hdr_sim_src_new_buffer (GstHdrSimSrc * self, GstBuffer ** buf)
{
  GstBufferPool *pool = gst_base_src_get_buffer_pool (GST_BASE_SRC (self));
  GstFlowReturn ret = GST_FLOW_OK;

  if (pool) {
    ret = gst_buffer_pool_acquire_buffer (pool, buf, NULL);
    gst_object_unref (pool);
    return ret;
  }
  *buf = gst_buffer_new_allocate (NULL, GST_VIDEO_INFO_SIZE (&self->info), NULL);
  if (!*buf) {
    GST_ELEMENT_ERROR (self, RESOURCE, FAILED, (NULL),
        ("could not allocate a %" G_GSIZE_FORMAT "-byte frame",
            GST_VIDEO_INFO_SIZE (&self->info)));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}

static gboolean
gst_hdr_sim_src_start (GstBaseSrc * src)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (src);
  std::string spec, error;
  sim::SceneOptions options;

  self->state->settings_warnings.post_pending (GST_ELEMENT (self));

  GST_OBJECT_LOCK (self);
  spec = self->scene ? self->scene : "";
  options.stack_mode = self->stack_mode == GST_HDR_SIM_SRC_STACK_MODE_MERGE ?
      sim::StackMode::Merge : sim::StackMode::Nearest;
  options.stack_response = self->crf_file ? self->crf_file : "";
  options.depth = self->scene_depth ? self->scene_depth : "";
  const autoexposure::NormalizedRect view = self->view;
  self->flushing = FALSE;
  GST_OBJECT_UNLOCK (self);

  try {
    std::shared_ptr<const sim::SceneSource> scene =
        sim::SceneSource::open (spec, &error, options);
    if (!scene) {
      /* The scene and the core's reason may quote a user's bytes. */
      GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
          ("Could not load scene \"%s\"", ae_quoted_input (spec.c_str ()).c_str ()), ("%s",
              ae_printable_text (error).c_str ()));
      return FALSE;
    }
    if (view.x != 0.0 || view.y != 0.0 || view.width != 1.0 || view.height != 1.0)
      scene = std::make_shared < sim::SceneWindow > (scene, view);
    GST_INFO_OBJECT (self, "scene %s", scene->description ().c_str ());
    self->state->renderer = std::make_unique<sim::FrameRenderer> (scene);
  } catch (const std::exception & e) {
    GST_ELEMENT_ERROR (self, RESOURCE, OPEN_READ,
        ("Could not load scene \"%s\"", ae_quoted_input (spec.c_str ()).c_str ()), ("%s",
            ae_printable_text (e.what ()).c_str ()));
    return FALSE;
  }

  self->state->applied_illumination.reset ();
  self->state->warned_layout = false;
  self->n_frames = 0;
  self->first_pts = GST_CLOCK_TIME_NONE;
  gst_video_info_init (&self->info);
  return TRUE;
}

static gboolean
gst_hdr_sim_src_stop (GstBaseSrc * src)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (src);

  self->state->renderer.reset ();
  self->state->applied_illumination.reset ();
  return TRUE;
}

static gboolean
gst_hdr_sim_src_unlock (GstBaseSrc * src)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (src);

  GST_OBJECT_LOCK (self);
  self->flushing = TRUE;
  if (self->clock_id)
    gst_clock_id_unschedule (self->clock_id);
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static gboolean
gst_hdr_sim_src_unlock_stop (GstBaseSrc * src)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (src);

  GST_OBJECT_LOCK (self);
  self->flushing = FALSE;
  GST_OBJECT_UNLOCK (self);
  return TRUE;
}

static gboolean
gst_hdr_sim_src_query (GstBaseSrc * src, GstQuery * query)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (src);

  if (GST_QUERY_TYPE (query) == GST_QUERY_LATENCY &&
      gst_base_src_is_live (src) && GST_VIDEO_INFO_FPS_N (&self->info) > 0) {
    /* A frame is delivered when its frame period is over. */
    GstClockTime latency = frames_to_time (&self->info, 1);
    GST_DEBUG_OBJECT (self, "latency %" GST_TIME_FORMAT, GST_TIME_ARGS (latency));
    gst_query_set_latency (query, TRUE, latency, latency);
    return TRUE;
  }
  return GST_BASE_SRC_CLASS (parent_class)->query (src, query);
}

/*
 * Live mode: frames are captured on a fixed cadence of the pipeline clock,
 * frame n at first_pts + n / fps, and delivered one frame period later.
 * Waiting happens before rendering, so settings written while a frame is
 * waiting apply to it (a request after frame k reaches frame k + delay).
 */
static GstFlowReturn
gst_hdr_sim_src_wait_for_frame (GstHdrSimSrc * self, GstClockTime * pts)
{
  const GstClockTime period = frames_to_time (&self->info, 1);
  GstClock *clock;
  GstClockTime base_time, now, target;
  GstClockID id;
  GstClockReturn ret;
  GstClockTimeDiff jitter = 0;

  if (!gst_base_src_is_live (GST_BASE_SRC (self))) {
    *pts = frames_to_time (&self->info, self->n_frames);
    return GST_FLOW_OK;
  }

  GST_OBJECT_LOCK (self);
  if (self->flushing) {
    GST_OBJECT_UNLOCK (self);
    return GST_FLOW_FLUSHING;
  }
  clock = GST_ELEMENT_CLOCK (self);
  if (!clock) {
    GST_OBJECT_UNLOCK (self);
    *pts = frames_to_time (&self->info, self->n_frames);
    return GST_FLOW_OK;
  }
  gst_object_ref (clock);
  base_time = GST_ELEMENT_CAST (self)->base_time;
  now = gst_clock_get_time (clock);
  now = now > base_time ? now - base_time : 0;

  /* Start the cadence now, and restart it when more than two frames late
   * (after a pause or a slow frame) instead of bursting to catch up. */
  if (!GST_CLOCK_TIME_IS_VALID (self->first_pts) ||
      now > self->first_pts + frames_to_time (&self->info,
          self->n_frames) + 2 * period) {
    if (GST_CLOCK_TIME_IS_VALID (self->first_pts))
      GST_DEBUG_OBJECT (self, "late at frame %" G_GUINT64_FORMAT
          ", restarting the cadence", self->n_frames);
    GstClockTime elapsed = frames_to_time (&self->info, self->n_frames);
    self->first_pts = now > elapsed ? now - elapsed : 0;
  }
  *pts = self->first_pts + frames_to_time (&self->info, self->n_frames);
  target = base_time + *pts + period;
  id = self->clock_id = gst_clock_new_single_shot_id (clock, target);
  GST_OBJECT_UNLOCK (self);

  ret = gst_clock_id_wait (id, &jitter);

  GST_OBJECT_LOCK (self);
  self->clock_id = NULL;
  gst_clock_id_unref (id);
  GST_OBJECT_UNLOCK (self);
  gst_object_unref (clock);

  if (ret == GST_CLOCK_UNSCHEDULED)
    return GST_FLOW_FLUSHING;
  return GST_FLOW_OK;
}

/* What the renderer needs from the properties, copied under the lock. */
struct FrameSnapshot
{
  autoexposure::ExposureSettings request;
  sim::SensorParameters sensor;
  std::shared_ptr<const sim::IlluminationScript> illumination;
  std::shared_ptr<const sim::MotionPath> motion;
  std::shared_ptr<const SimTarget> target;
  std::shared_ptr<const sim::BoxScript> object;
  guint seed;
  sim::LatencyModel latency;
  gboolean ground_truth_lines;
  gboolean report_settings;
  guint64 setting_writes;
};

static FrameSnapshot
gst_hdr_sim_src_snapshot (GstHdrSimSrc * self)
{
  FrameSnapshot s;

  GST_OBJECT_LOCK (self);
  s.request.exposure_us = self->exposure_us;
  s.request.gain_db = self->gain_db;
  s.request.focus = self->focus;
  s.sensor.full_well_e = self->full_well_e;
  s.sensor.read_noise_e = self->read_noise_e;
  s.sensor.radiance_scale = self->radiance_scale;
  s.sensor.bit_depth = self->bit_depth;
  s.sensor.response = to_response_curve (self->response);
  s.illumination = self->state->illumination;
  s.motion = self->state->motion;
  s.target = self->state->target;
  s.object = self->state->object;
  s.seed = self->seed;
  s.latency.delay_frames = self->control_delay;
  s.latency.jitter = self->delay_jitter;
  s.latency.write_drop = self->write_drop;
  s.latency.seed = self->seed;
  s.ground_truth_lines = self->ground_truth_lines;
  s.report_settings = self->report_settings;
  s.setting_writes = self->setting_writes;
  GST_OBJECT_UNLOCK (self);
  return s;
}

/* Ground truth for benchmarks: where the target's outline is in frame @n. */
static void
post_target_truth (GstHdrSimSrc * self, guint64 n, GstClockTime pts, const double corners[8])
{
  GValue array = G_VALUE_INIT;
  g_value_init (&array, GST_TYPE_ARRAY);
  for (int i = 0; i < 8; i++) {
    GValue v = G_VALUE_INIT;
    g_value_init (&v, G_TYPE_DOUBLE);
    g_value_set_double (&v, corners[i]);
    gst_value_array_append_and_take_value (&array, &v);
  }
  GstStructure *s = gst_structure_new ("hdrsimsrc-target",
      "frame", G_TYPE_UINT64, n, "timestamp", G_TYPE_UINT64, (guint64) pts, NULL);
  gst_structure_take_value (s, "corners", &array);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_element (GST_OBJECT (self), s));
}

/* Ground truth for line detectors: the scene's straight edges in frame @n,
 * as 4 doubles (x0, y0, x1, y1 in pixels, pixel centres at integers) each. */
static void
post_lines_truth (GstHdrSimSrc * self, guint64 n, GstClockTime pts,
    const sim::LineSegments & lines)
{
  GValue array = G_VALUE_INIT;
  g_value_init (&array, GST_TYPE_ARRAY);
  for (const sim::LineSegment &l : lines) {
    for (double x : {l.x0_px, l.y0_px, l.x1_px, l.y1_px}) {
      GValue v = G_VALUE_INIT;
      g_value_init (&v, G_TYPE_DOUBLE);
      g_value_set_double (&v, x);
      gst_value_array_append_and_take_value (&array, &v);
    }
  }
  GstStructure *s = gst_structure_new ("hdrsimsrc-lines",
      "frame", G_TYPE_UINT64, n, "timestamp", G_TYPE_UINT64, (guint64) pts,
      "count", G_TYPE_UINT, (guint) lines.size (), NULL);
  gst_structure_take_value (s, "lines", &array);
  gst_element_post_message (GST_ELEMENT (self),
      gst_message_new_element (GST_OBJECT (self), s));
}

static GstFlowReturn
gst_hdr_sim_src_create (GstPushSrc * psrc, GstBuffer ** outbuf)
{
  GstHdrSimSrc *self = GST_HDR_SIM_SRC (psrc);
  HdrSimState *st = self->state;
  GstClockTime pts;
  GstFlowReturn ret;
  GstBuffer *buf;
  GstVideoFrame frame;

  if (GST_VIDEO_INFO_FORMAT (&self->info) == GST_VIDEO_FORMAT_UNKNOWN ||
      !st->renderer) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL),
        ("format was not negotiated before the first frame"));
    return GST_FLOW_NOT_NEGOTIATED;
  }

  ret = gst_hdr_sim_src_wait_for_frame (self, &pts);
  if (ret != GST_FLOW_OK)
    return ret;

  FrameSnapshot snap = gst_hdr_sim_src_snapshot (self);

  /* The current request was written after frame n − 1: it reaches frame
   * n − 1 + control_delay, a frame later on a jitter draw, never when its
   * write is dropped. A changed latency applies to new writes only. */
  const guint64 n = self->n_frames;
  if (snap.latency != st->latency.model ())
    st->latency.set_model (snap.latency);
  /* A setting written again, unchanged, is a new write where the last was lost. */
  const bool rewritten = snap.setting_writes != st->setting_writes_seen;
  st->setting_writes_seen = snap.setting_writes;
  if (n == 0)
    st->latency.reset (snap.request);
  else if (!st->latency.write (n - 1, snap.request, rewritten))
    GST_DEBUG_OBJECT (self, "dropped the write after frame %" G_GUINT64_FORMAT
        " (%.0f us, %.2f dB, focus %.3f)", n - 1, snap.request.exposure_us,
        snap.request.gain_db, snap.request.focus);

  sim::FrameRequest request;
  request.index = n;
  request.time_s = (gdouble) pts / GST_SECOND;
  request.settings = st->latency.in_effect (n);

  ret = gst_hdr_sim_src_new_buffer (self, &buf);
  if (ret != GST_FLOW_OK)
    return ret;
  /* A downstream pool's GstVideoMeta is taken by gst_video_frame_map() as
   * it comes; the renderer would write wherever it points. */
  const gsize row_bytes = (gsize) GST_VIDEO_INFO_COMP_PSTRIDE (&self->info, 0) *
      GST_VIDEO_INFO_WIDTH (&self->info);
  gboolean mapped = gst_video_frame_map (&frame, &self->info, buf, GST_MAP_WRITE);
  if (mapped && !ae_video_frame_plane_fits (&frame, 0, row_bytes)) {
    gst_video_frame_unmap (&frame);
    mapped = FALSE;
  }
  if (!mapped && gst_buffer_get_video_meta (buf)) {
    if (!st->warned_layout) {
      GstVideoMeta *vmeta = gst_buffer_get_video_meta (buf);
      GST_ELEMENT_WARNING (self, STREAM, FORMAT,
          ("A downstream buffer's video meta (offset %" G_GSIZE_FORMAT ", stride %d) does "
              "not fit its %" G_GSIZE_FORMAT " bytes; frames are rendered into buffers of "
              "the source's own instead.", vmeta->offset[0], vmeta->stride[0],
              gst_buffer_get_size (buf)), (NULL));
      st->warned_layout = true;
    }
    gst_buffer_unref (buf);
    buf = gst_buffer_new_allocate (NULL, GST_VIDEO_INFO_SIZE (&self->info), NULL);
    mapped = buf && gst_video_frame_map (&frame, &self->info, buf, GST_MAP_WRITE);
  }
  if (!mapped) {
    if (buf)
      gst_buffer_unref (buf);
    GST_ELEMENT_ERROR (self, RESOURCE, WRITE, (NULL),
        ("could not map the output buffer"));
    return GST_FLOW_ERROR;
  }

  try {
    sim::FrameRenderer & r = *st->renderer;
    gint64 t_start = g_get_monotonic_time ();

    r.set_sensor (snap.sensor);
    if (snap.illumination != st->applied_illumination) {
      r.set_illumination (*snap.illumination);
      st->applied_illumination = snap.illumination;
    }
    r.set_motion (*snap.motion);
    if (snap.target != st->applied_target) {
      r.set_target (snap.target->script, snap.target->pattern);
      st->applied_target = snap.target;
    }
    if (*snap.object != r.box ())
      r.set_box (*snap.object);
    r.set_seed (snap.seed);
    r.render (request, (guint8 *) GST_VIDEO_FRAME_PLANE_DATA (&frame, 0),
        GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0));

    GST_LOG_OBJECT (self, "frame %" G_GUINT64_FORMAT " (%.0f us, %.2f dB, "
        "focus %.3f) rendered in %" G_GINT64_FORMAT " us", n,
        request.settings.exposure_us, request.settings.gain_db,
        request.settings.focus, g_get_monotonic_time () - t_start);
  } catch (const std::exception & e) {
    gst_video_frame_unmap (&frame);
    gst_buffer_unref (buf);
    GST_ELEMENT_ERROR (self, LIBRARY, FAILED, (NULL),
        ("rendering frame %" G_GUINT64_FORMAT " failed: %s", n, e.what ()));
    return GST_FLOW_ERROR;
  }
  gst_video_frame_unmap (&frame);

  GST_BUFFER_PTS (buf) = pts;
  GST_BUFFER_DTS (buf) = pts;
  GST_BUFFER_DURATION (buf) = frames_to_time (&self->info, 1);
  GST_BUFFER_OFFSET (buf) = n;
  GST_BUFFER_OFFSET_END (buf) = n + 1;
  if (n == 0)
    GST_BUFFER_FLAG_SET (buf, GST_BUFFER_FLAG_DISCONT);
  if (snap.report_settings) {
    GstAeFrameSettingsMeta *meta = gst_buffer_add_ae_frame_settings_meta (buf,
        request.settings.exposure_us, request.settings.gain_db,
        request.settings.focus, GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
    /* GRAY16_LE caps do not say how many of the 16 bits are used; the meta
     * does (and without it, nothing does, as with a real camera). */
    if (meta)
      meta->bit_depth = (guint) st->renderer->sensor ().parameters ().bit_depth;
  }

  double corners[8];
  if (st->renderer->target_corners (n, corners))
    post_target_truth (self, n, pts, corners);
  if (snap.ground_truth_lines)
    post_lines_truth (self, n, pts, st->renderer->ground_truth_lines (n));

  self->n_frames = n + 1;
  *outbuf = buf;
  return GST_FLOW_OK;
}

static void
gst_hdr_sim_src_class_init (GstHdrSimSrcClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseSrcClass *basesrc_class = GST_BASE_SRC_CLASS (klass);
  GstPushSrcClass *pushsrc_class = GST_PUSH_SRC_CLASS (klass);
  const GParamFlags rw = (GParamFlags) (G_PARAM_READWRITE |
      G_PARAM_STATIC_STRINGS | G_PARAM_EXPLICIT_NOTIFY);
  const GParamFlags playing = (GParamFlags) (rw | GST_PARAM_MUTABLE_PLAYING);
  const GParamFlags ready = (GParamFlags) (rw | GST_PARAM_MUTABLE_READY);

  gobject_class->set_property = gst_hdr_sim_src_set_property;
  gobject_class->get_property = gst_hdr_sim_src_get_property;
  gobject_class->finalize = gst_hdr_sim_src_finalize;

  /**
   * GstHdrSimSrc:scene:
   *
   * Where the radiance comes from; read when the element starts.
   */
  properties[PROP_SCENE] = g_param_spec_string ("scene", "Scene",
      "Radiance file (.exr, .hdr, .pfm; scaled on load so its median "
      "luminance is 0.18), builtin:NAME (builtin:default, a room with a "
      "window and a lamp, > 14 stops), stack:DIR (real images listed in "
      "DIR/exposures.txt as 'FILE SECONDS [GAIN_DB]', see stack-mode) or "
      "stack-seq:DIR (numbered sub-folders of stacks, frame n shows the "
      "n-th, the last one after the end); empty means builtin:default. "
      "Read when the element starts",
      DEFAULT_SCENE, ready);

  /**
   * GstHdrSimSrc:exposure:
   *
   * Requested shutter time; frames use it after #GstHdrSimSrc:control-delay.
   */
  properties[PROP_EXPOSURE] = g_param_spec_double ("exposure", "Exposure",
      "Exposure time in microseconds (takes effect after control-delay frames)",
      1.0, 1e7, DEFAULT_EXPOSURE, playing);

  /**
   * GstHdrSimSrc:gain:
   *
   * Requested analogue gain, applied after the full-well clip.
   */
  properties[PROP_GAIN] = g_param_spec_double ("gain", "Gain",
      "Analogue gain in dB (takes effect after control-delay frames)",
      0.0, 48.0, DEFAULT_GAIN, playing);

  /**
   * GstHdrSimSrc:focus:
   *
   * Requested lens position in dioptres: a point at depth z is sharp when
   * focus = 1/z. The range holds 14 positions 0.1 D apart, the focus levels
   * of the joint exposure and focus paper's camera.
   */
  properties[PROP_FOCUS] = g_param_spec_double ("focus", "Focus",
      "Lens position 0..1.3, focused at 1/z = focus dioptres (0: infinity, "
      "0.5: 2 m, 1: 1 m, 1.3: 0.77 m); a point at depth z blurs with sigma "
      "= 0.04 x width x |1/z - focus| px, so a scene without depth (at 2 m) "
      "is sharp at 0.5 and blurs to 2 % of the width at 0 and 1 (takes "
      "effect after control-delay frames)", 0.0, sim::kFocusMax, DEFAULT_FOCUS,
      playing);

  /**
   * GstHdrSimSrc:control-delay:
   *
   * The sensor's setting latency.
   */
  properties[PROP_CONTROL_DELAY] = g_param_spec_uint ("control-delay",
      "Control delay",
      "Frames until exposure, gain and focus take effect: a value written "
      "after frame k has been produced is used from frame k + control-delay "
      "(1 = the next frame)", 1, 32, DEFAULT_CONTROL_DELAY, playing);

  /**
   * GstHdrSimSrc:illumination:
   *
   * How the scene's light changes with time. A malformed script is
   * reported with a warning message and the previous one is kept.
   */
  properties[PROP_ILLUMINATION] = g_param_spec_string ("illumination",
      "Illumination",
      "Light script: terms 'name,key=value,...' joined by ';', each taking "
      "layer=daylight|lamp|target|all (default all; sunset: daylight), frames "
      "counted from start. constant[,factor=F]; "
      "ramp,to=B,frames=N[,from=A][,start=S]; step,frame=K,factor=F[,before=A]; "
      "sunset,frames=N[,stops=8][,start=S] (smooth fall by S stops); sunrise (the same, rising); "
      "flicker,hz=F[,depth=1][,phase=DEG] (1 + D*sin, averaged over the "
      "shutter). Example: 'sunset,frames=300,stops=8;step,layer=lamp,frame=150,"
      "factor=0'. File scenes have only the daylight layer",
      DEFAULT_ILLUMINATION, playing);

  /**
   * GstHdrSimSrc:motion:
   *
   * Camera motion. A malformed value is reported and the previous kept.
   */
  properties[PROP_MOTION] = g_param_spec_string ("motion", "Motion",
      "'none' or 'pan[,speed=PX_PER_FRAME][,width=W]': the frame is a window "
      "moving back and forth over a scene W (default 1.5) times as wide, "
      "speed (default 2) output pixels per frame", DEFAULT_MOTION, playing);

  /**
   * GstHdrSimSrc:target:
   *
   * An AprilTag in front of the scene, with its own light (illumination
   * layer "target"). While one is set, an element message "hdrsimsrc-target"
   * gives each frame's ground truth: its outline's corners in pixels.
   */
  properties[PROP_TARGET] = g_param_spec_string ("target", "Target",
      "'none' or 'tag[,family=tag36h11][,id=0][,x=0.5][,y=0.5][,size=0.25][,from=S0]"
      "[,start=K][,frames=100][,angle=DEG][,irradiance=0.25][,black=0.03][,white=0.8]': "
      "a tag centred at x,y (fractions of the frame), size its side as a fraction of the "
      "frame height (growing from S0 over frames N from frame K: an approach), lit with "
      "irradiance (scene units; the scene's median is 0.18) times the illumination "
      "layer 'target'. Posts 'hdrsimsrc-target' messages with the ground-truth corners",
      DEFAULT_TARGET, playing);

  /**
   * GstHdrSimSrc:seed:
   *
   * Noise seed; the same seed and frame number give the same pixels.
   */
  properties[PROP_SEED] = g_param_spec_uint ("seed", "Seed",
      "Noise seed: the same seed, frame number and settings give identical "
      "frames", 0, G_MAXUINT, DEFAULT_SEED, playing);

  /**
   * GstHdrSimSrc:bit-depth:
   *
   * ADC resolution for GRAY16_LE.
   */
  properties[PROP_BIT_DEPTH] = g_param_spec_int ("bit-depth", "Bit depth",
      "Significant bits of GRAY16_LE samples (values 0..2^bits-1, LSB "
      "aligned); GRAY8 and BGR are always 8 bits", 8, 16, DEFAULT_BIT_DEPTH,
      playing);

  /**
   * GstHdrSimSrc:response:
   *
   * Tone curve between the normalised signal and the code.
   */
  properties[PROP_RESPONSE] = g_param_spec_enum ("response", "Response",
      "Response curve applied to the normalised signal before quantisation",
      GST_TYPE_HDR_SIM_SRC_RESPONSE, DEFAULT_RESPONSE, playing);

  /**
   * GstHdrSimSrc:stack-mode:
   *
   * How a `stack:` or `stack-seq:` scene becomes frames; read at start.
   */
  properties[PROP_STACK_MODE] = g_param_spec_enum ("stack-mode", "Stack mode",
      "Exposure stack scenes: nearest returns the real image captured "
      "closest to the requested exposure x gain (no camera model, noise, "
      "motion or target), merge renders a radiance map merged from the "
      "stack through the camera model. Read when the element starts",
      GST_TYPE_HDR_SIM_SRC_STACK_MODE, DEFAULT_STACK_MODE, ready);

  /**
   * GstHdrSimSrc:crf-file:
   *
   * The stack's inverse response for stack-mode=merge.
   */
  properties[PROP_CRF_FILE] = g_param_spec_string ("crf-file", "CRF file",
      "Inverse camera response of the stack's images for stack-mode=merge: "
      "a response file (docs/camera-response.md) or builtin:NAME (linear, "
      "gamma, srgb); empty recovers it from the stack. Read when the "
      "element starts",
      DEFAULT_CRF_FILE, ready);

  /**
   * GstHdrSimSrc:full-well:
   *
   * Saturation charge; at 0 dB it maps to the largest code.
   */
  properties[PROP_FULL_WELL] = g_param_spec_double ("full-well", "Full well",
      "Pixel saturation in electrons; at 0 dB gain it is the top of the ADC "
      "range", 1.0, 1e7, DEFAULT_FULL_WELL, playing);

  /**
   * GstHdrSimSrc:read-noise:
   *
   * Noise added to the photon shot noise before the gain.
   */
  properties[PROP_READ_NOISE] = g_param_spec_double ("read-noise",
      "Read noise", "RMS read noise in electrons (shot noise is always on)",
      0.0, 1e4, DEFAULT_READ_NOISE, playing);

  /**
   * GstHdrSimSrc:radiance-scale:
   *
   * Sensitivity: electrons = radiance × radiance-scale × exposure.
   */
  properties[PROP_RADIANCE_SCALE] = g_param_spec_double ("radiance-scale",
      "Radiance scale",
      "Electrons per microsecond per unit of scene radiance; the default 1 "
      "puts a mid-grey point (radiance 0.18) at 18 % of a 10000 e- full well "
      "at 10000 us and 0 dB", 1e-9, 1e9, DEFAULT_RADIANCE_SCALE, playing);

  /**
   * GstHdrSimSrc:is-live:
   *
   * Live mode follows the clock at the frame rate; otherwise frames are made
   * as fast as downstream takes them (deterministic closed-loop tests).
   */
  properties[PROP_IS_LIVE] = g_param_spec_boolean ("is-live", "Is live",
      "Produce frames in real time on the pipeline clock (FALSE: as fast as "
      "possible, timestamps still at the frame rate)", DEFAULT_IS_LIVE, ready);

  /**
   * GstHdrSimSrc:scene-depth:
   *
   * Depth of a radiance-file scene, for the defocus; read at start.
   */
  properties[PROP_SCENE_DEPTH] = g_param_spec_string ("scene-depth",
      "Scene depth",
      "Radiance-file scenes only: a distance in metres for the whole scene, "
      "or a depth image of the file's size (float in metres, e.g. .exr or "
      ".pfm; 16-bit .png in millimetres); empty: the scene is at 2 m, sharp "
      "at focus 0.5. builtin:default carries its own depth. Read when the "
      "element starts", DEFAULT_SCENE_DEPTH, ready);

  /**
   * GstHdrSimSrc:object:
   *
   * A box with its own depth in front of the scene (the test-focus object).
   */
  properties[PROP_OBJECT] = g_param_spec_string ("object", "Object",
      "'none' or 'box[,x=0.4][,y=0.62][,size=0.3][,from=1.9][,to=1.1]"
      "[,start=0][,frames=99][,irradiance=0.4][,lamp=0.3][,white=0.75]"
      "[,black=0.04]': a square box face (side size metres, a dark square "
      "half as wide in its middle) centred at x,y (fractions of the frame), "
      "its distance falling linearly from 'from' to 'to' metres over frames "
      "N from frame K, defocused by its own depth, lit by irradiance x the "
      "daylight layer + lamp x the lamp layer", DEFAULT_OBJECT, playing);

  /**
   * GstHdrSimSrc:case:
   *
   * One of the six test cases of Nguyen & Jeon's joint AE/AF paper.
   */
  properties[PROP_CASE] = g_param_spec_string ("case", "Case",
      "A test case of the joint exposure and focus paper, 100 frames: "
      "normal, pan-tilt (10 degree pans every 25 frames), test-focus (a box "
      "approaching from 1.9 m to 1.1 m), test-exposure (the desk lamp on "
      "and off every 25 frames), pan-tilt+test-exposure, "
      "test-focus+test-exposure. Sets scene, illumination, motion, object "
      "and num-buffers; properties after it on a launch line override",
      DEFAULT_CASE, ready);

  /**
   * GstHdrSimSrc:ground-truth-lines:
   *
   * Post the scene's straight edges with every frame, for line detectors.
   */
  properties[PROP_GROUND_TRUTH_LINES] = g_param_spec_boolean ("ground-truth-lines",
      "Ground-truth lines",
      "Post an element message hdrsimsrc-lines with every frame: frame, "
      "timestamp, count and lines (4 doubles x0, y0, x1, y1 per edge, pixels, "
      "pixel centres at integers) of the procedural scene's visible straight "
      "edges, the box's included; empty for radiance files and stacks",
      FALSE, playing);

  /**
   * GstHdrSimSrc:report-settings:
   *
   * Attach the frame-settings meta. Off, the buffers carry no record of
   * their settings (nor of the GRAY16_LE bit depth), like aravissrc's and
   * v4l2src's, and autoexposure pairs frames by its own control-delay.
   */
  properties[PROP_REPORT_SETTINGS] = g_param_spec_boolean ("report-settings",
      "Report settings",
      "Attach a frame-settings meta (exposure, gain, focus, bit depth) saying "
      "what each frame was taken with; FALSE: no meta, like a real camera "
      "(aravissrc, v4l2src)", DEFAULT_REPORT_SETTINGS, playing);

  /**
   * GstHdrSimSrc:delay-jitter:
   *
   * A register write that lands late, as over GigE or USB at high frame
   * rates; drawn per changed value from #GstHdrSimSrc:seed.
   */
  properties[PROP_DELAY_JITTER] = g_param_spec_double ("delay-jitter",
      "Delay jitter",
      "Chance (0..1) that a changed exposure, gain or focus takes effect one "
      "frame later than control-delay; deterministic for a seed",
      0.0, 1.0, DEFAULT_DELAY_JITTER, playing);

  /**
   * GstHdrSimSrc:write-drop:
   *
   * A register write the camera ignores; drawn per changed value from
   * #GstHdrSimSrc:seed.
   */
  properties[PROP_WRITE_DROP] = g_param_spec_double ("write-drop",
      "Write drop",
      "Chance (0..1) that a changed exposure, gain or focus is ignored: the "
      "frames keep the previous setting until the next write (a changed value, "
      "or the lost one set again); deterministic for a seed", 0.0, 1.0, DEFAULT_WRITE_DROP, playing);

  /**
   * GstHdrSimSrc:view:
   *
   * The part of the scene this camera sees, so that several cameras can
   * look at different parts of one scene (a rig); read at start.
   */
  properties[PROP_VIEW] = g_param_spec_string ("view", "View",
      "'x,y,width,height' in fractions of the scene: the frame shows that part of it "
      "(the whole rendered at the frame's size over width × height, then cropped). "
      "Not applied to exposure stacks in nearest mode. Read when the element starts",
      DEFAULT_VIEW, ready);
  g_object_class_install_properties (gobject_class, N_PROPERTIES, properties);

  gst_element_class_set_static_metadata (element_class,
      "Simulated HDR camera", "Source/Video",
      "Renders a high-dynamic-range scene through a camera model with "
      "exposure, gain, focus, noise and setting latency",
      "autoexposure project");
  gst_element_class_add_static_pad_template (element_class, &src_template);

  basesrc_class->fixate = gst_hdr_sim_src_fixate;
  basesrc_class->set_caps = gst_hdr_sim_src_set_caps;
  basesrc_class->decide_allocation = gst_hdr_sim_src_decide_allocation;
  basesrc_class->start = gst_hdr_sim_src_start;
  basesrc_class->stop = gst_hdr_sim_src_stop;
  basesrc_class->unlock = gst_hdr_sim_src_unlock;
  basesrc_class->unlock_stop = gst_hdr_sim_src_unlock_stop;
  basesrc_class->query = gst_hdr_sim_src_query;
  pushsrc_class->create = gst_hdr_sim_src_create;

  gst_type_mark_as_plugin_api (GST_TYPE_HDR_SIM_SRC_RESPONSE, (GstPluginAPIFlags) 0);
}

static void
gst_hdr_sim_src_init (GstHdrSimSrc * self)
{
  self->state = new HdrSimState ();
  self->scene = g_strdup (DEFAULT_SCENE);
  self->exposure_us = DEFAULT_EXPOSURE;
  self->gain_db = DEFAULT_GAIN;
  self->focus = DEFAULT_FOCUS;
  self->control_delay = DEFAULT_CONTROL_DELAY;
  self->illumination = g_strdup (DEFAULT_ILLUMINATION);
  self->motion = g_strdup (DEFAULT_MOTION);
  self->target = g_strdup (DEFAULT_TARGET);
  self->seed = DEFAULT_SEED;
  self->bit_depth = DEFAULT_BIT_DEPTH;
  self->response = DEFAULT_RESPONSE;
  self->full_well_e = DEFAULT_FULL_WELL;
  self->read_noise_e = DEFAULT_READ_NOISE;
  self->radiance_scale = DEFAULT_RADIANCE_SCALE;
  self->stack_mode = DEFAULT_STACK_MODE;
  self->crf_file = g_strdup (DEFAULT_CRF_FILE);
  self->scene_depth = g_strdup (DEFAULT_SCENE_DEPTH);
  self->view = autoexposure::NormalizedRect ();
  self->object = g_strdup (DEFAULT_OBJECT);
  self->paper_case = g_strdup (DEFAULT_CASE);
  self->report_settings = DEFAULT_REPORT_SETTINGS;
  self->delay_jitter = DEFAULT_DELAY_JITTER;
  self->write_drop = DEFAULT_WRITE_DROP;
  self->first_pts = GST_CLOCK_TIME_NONE;
  gst_video_info_init (&self->info);

  gst_base_src_set_format (GST_BASE_SRC (self), GST_FORMAT_TIME);
  gst_base_src_set_live (GST_BASE_SRC (self), DEFAULT_IS_LIVE);
}
