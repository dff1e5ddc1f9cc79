/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "source_actuator.h"

#include "v4l2_controls.h"

#include <cmath>
#include <cstring>
#include <vector>

#include <gst/base/gstbasesrc.h>

#ifdef HAVE_ARAVIS
#include <arv.h>
#endif

GST_DEBUG_CATEGORY_EXTERN (gst_autoexposure_debug);
#define GST_CAT_DEFAULT gst_autoexposure_debug

using autoexposure::ExposureLimits;
using autoexposure::ExposureSettings;

struct SourceActuator::Axis {
  const char *self_property = nullptr;  /* "exposure", "gain", "focus" */
  GObject *target = nullptr;            /* the source or one of its children */
  GParamSpec *pspec = nullptr;
  double scale = 1.0;                   /* element units → source units */
  AeGainUnits units = AE_GAIN_UNITS_DB; /* the gain axis: how dB reach the source */
  std::string v4l2_control;             /* set: written into extra-controls */
  /* aravissrc exposure/gain: written to its ArvCamera, not its property. */
  GObject *camera_source = nullptr;     /* the aravissrc, for its camera */
  gboolean camera_write_failed = FALSE; /* the camera refused the last write */
  gulong notify_handler = 0;            /* the application's changes, on the element */
  gboolean target_dropped = FALSE;      /* the device lacks the control: not written */
};

namespace {

enum { AXIS_EXPOSURE, AXIS_GAIN, AXIS_FOCUS, N_AXES };

thread_local gboolean worker_writing = FALSE;

/* v4l2's exposure_time_absolute counts 100 µs units. */
constexpr double kV4l2ExposureUnitUs = 100.0;

/* The lowest gain a linear factor of 0 (or less) stands for. */
constexpr double kLinearGainFloorDb = -100.0;

/* An element value (µs, dB, focus) in the source's units. */
double
to_source (const SourceActuator::Axis & a, double v)
{
  if (a.units == AE_GAIN_UNITS_LINEAR)
    return std::pow (10.0, v / 20.0);
  return v * a.scale;
}

/* A source value in the element's units. */
double
from_source (const SourceActuator::Axis & a, double v)
{
  if (a.units == AE_GAIN_UNITS_LINEAR)
    return v > 0.0 ? std::fmax (20.0 * std::log10 (v), kLinearGainFloorDb) : kLinearGainFloorDb;
  return v / a.scale;
}

gboolean
is_numeric (GParamSpec * p)
{
  switch (G_TYPE_FUNDAMENTAL (p->value_type)) {
    case G_TYPE_DOUBLE:
    case G_TYPE_FLOAT:
    case G_TYPE_INT:
    case G_TYPE_UINT:
    case G_TYPE_LONG:
    case G_TYPE_ULONG:
    case G_TYPE_INT64:
    case G_TYPE_UINT64:
      return TRUE;
    default:
      return FALSE;
  }
}

/* The range of a numeric param spec, as doubles. */
void
numeric_range (GParamSpec * p, double *lo, double *hi)
{
#define RANGE(T, t) \
    *lo = (double) G_PARAM_SPEC_##T (p)->minimum; \
    *hi = (double) G_PARAM_SPEC_##T (p)->maximum; return;
  switch (G_TYPE_FUNDAMENTAL (p->value_type)) {
    case G_TYPE_DOUBLE: RANGE (DOUBLE, double)
    case G_TYPE_FLOAT: RANGE (FLOAT, float)
    case G_TYPE_INT: RANGE (INT, int)
    case G_TYPE_UINT: RANGE (UINT, uint)
    case G_TYPE_LONG: RANGE (LONG, long)
    case G_TYPE_ULONG: RANGE (ULONG, ulong)
    case G_TYPE_INT64: RANGE (INT64, int64)
    case G_TYPE_UINT64: RANGE (UINT64, uint64)
    default:
      *lo = -G_MAXDOUBLE;
      *hi = G_MAXDOUBLE;
  }
#undef RANGE
}

/* Stores @v into @to (of @p's type), clamped to @p's range and rounded for integers. */
void
set_numeric (GValue * to, GParamSpec * p, double v)
{
  double lo, hi;
  numeric_range (p, &lo, &hi);
  v = std::fmin (std::fmax (v, lo), hi);
  switch (G_TYPE_FUNDAMENTAL (p->value_type)) {
    case G_TYPE_DOUBLE: g_value_set_double (to, v); break;
    case G_TYPE_FLOAT: g_value_set_float (to, (float) v); break;
    case G_TYPE_INT: g_value_set_int (to, (gint) std::lround (v)); break;
    case G_TYPE_UINT: g_value_set_uint (to, (guint) std::llround (v)); break;
    case G_TYPE_LONG: g_value_set_long (to, std::lround (v)); break;
    case G_TYPE_ULONG: g_value_set_ulong (to, (gulong) std::llround (v)); break;
    case G_TYPE_INT64: g_value_set_int64 (to, std::llround (v)); break;
    case G_TYPE_UINT64: g_value_set_uint64 (to, (guint64) std::llround (v)); break;
    default: break;
  }
}

gboolean
get_numeric (GObject * obj, GParamSpec * p, double *out)
{
  if (!(p->flags & G_PARAM_READABLE))
    return FALSE;
  GValue v = G_VALUE_INIT;
  g_value_init (&v, G_TYPE_DOUBLE);
  GValue raw = G_VALUE_INIT;
  g_value_init (&raw, p->value_type);
  g_object_get_property (obj, p->name, &raw);
  gboolean ok = g_value_transform (&raw, &v);
  if (ok)
    *out = g_value_get_double (&v);
  g_value_unset (&raw);
  g_value_unset (&v);
  return ok;
}

/* Writes @v (element units) to @axis's property on the source. */
void
write_to_source (SourceActuator::Axis * axis, double v)
{
  v = to_source (*axis, v);
  GValue to = G_VALUE_INIT;
  g_value_init (&to, axis->pspec->value_type);
  if (!axis->v4l2_control.empty ()) {
    /* Keep the user's other controls; only this one changes. */
    GstStructure *controls = NULL;
    g_object_get (axis->target, "extra-controls", &controls, NULL);
    if (controls == NULL)
      controls = gst_structure_new_empty ("controls");
    /* exposure_time_absolute of 0 is not an exposure: at least 1. */
    const double least = axis->scale != 1.0 ? 1.0 : -G_MAXINT;
    gst_structure_set (controls, axis->v4l2_control.c_str (), G_TYPE_INT,
        (gint) std::lround (std::fmin (std::fmax (v, least), G_MAXINT)), NULL);
    g_value_take_boxed (&to, controls);
  } else {
    set_numeric (&to, axis->pspec, v);
  }
  g_object_set_property (axis->target, axis->pspec->name, &to);
  g_value_unset (&to);
}

#ifdef HAVE_ARAVIS
/*
 * aravissrc's exposure and gain go to its ArvCamera, not its properties:
 * aravissrc holds its object lock in create() for the whole wait for the
 * next frame, and its set_property takes that lock, so a property write
 * lands one or two frames late, at random. The ArvCamera itself is not
 * behind that lock: writing to it takes effect on the next frame the
 * camera starts.
 */
void
write_to_arv_camera (GstElement * self, SourceActuator::Axis * axis, double v)
{
  v = to_source (*axis, v);
  ArvCamera *camera = NULL;
  g_object_get (axis->camera_source, "camera", &camera, NULL);
  if (camera == NULL)
    return;
  GError *err = NULL;
  if (g_str_equal (axis->self_property, "exposure"))
    arv_camera_set_exposure_time (camera, v, &err);
  else
    arv_camera_set_gain (camera, v, &err);
  if (err != NULL) {
    GST_WARNING_OBJECT (self, "writing %s %g to the camera: %s", axis->self_property, v,
        err->message);
    g_error_free (err);
  }
  /* Seen by confirm(): the write is retried. */
  axis->camera_write_failed = err != NULL;
  g_object_unref (camera);
}
#endif

/* Resolves @name on @source: "a::b" through the child proxy, else a plain property. */
gboolean
find_numeric_property (GstElement * source, const std::string & name, GObject ** target,
    GParamSpec ** pspec)
{
  GObject *obj = NULL;
  GParamSpec *p = NULL;

  if (name.find ("::") != std::string::npos) {
    if (!GST_IS_CHILD_PROXY (source)
        || !gst_child_proxy_lookup (GST_CHILD_PROXY (source), name.c_str (), &obj, &p))
      return FALSE;
  } else {
    p = g_object_class_find_property (G_OBJECT_GET_CLASS (source), name.c_str ());
    if (p == NULL)
      return FALSE;
    obj = G_OBJECT (gst_object_ref (source));
  }
  if (!is_numeric (p) || !(p->flags & G_PARAM_WRITABLE)) {
    g_object_unref (obj);
    return FALSE;
  }
  *target = obj;
  *pspec = p;
  return TRUE;
}

gboolean
is_v4l2src (GstElement * e)
{
  return g_str_equal (G_OBJECT_TYPE_NAME (e), "GstV4l2Src")
      && g_object_class_find_property (G_OBJECT_GET_CLASS (e), "extra-controls") != NULL;
}

gboolean
can_drive (GstElement * e, const std::string & exposure_name)
{
  if (is_v4l2src (e))
    return TRUE;
  GObject *obj;
  GParamSpec *p;
  if (!find_numeric_property (e, exposure_name, &obj, &p))
    return FALSE;
  g_object_unref (obj);
  return TRUE;
}

/* The element feeding @pad, looking through bins' ghost pads. */
GstElement *
upstream_element (GstPad * sinkpad)
{
  GstPad *pad = gst_pad_get_peer (sinkpad);
  while (pad != NULL) {
    if (GST_IS_GHOST_PAD (pad)) {
      /* A bin's source ghost pad: look inside the bin. */
      GstPad *target = gst_ghost_pad_get_target (GST_GHOST_PAD (pad));
      gst_object_unref (pad);
      pad = target;
      continue;
    }
    if (GST_IS_PROXY_PAD (pad)) {
      /* The inside of a bin's sink ghost pad: continue outside the bin. */
      GstProxyPad *ghost = gst_proxy_pad_get_internal (GST_PROXY_PAD (pad));
      gst_object_unref (pad);
      pad = ghost ? gst_pad_get_peer (GST_PAD (ghost)) : NULL;
      if (ghost)
        gst_object_unref (ghost);
      continue;
    }
    GstElement *e = gst_pad_get_parent_element (pad);
    gst_object_unref (pad);
    return e;
  }
  return NULL;
}

GstPad *
first_sink_pad (GstElement * e)
{
  GstPad *found = NULL;
  GST_OBJECT_LOCK (e);
  if (e->sinkpads)
    found = GST_PAD (gst_object_ref (e->sinkpads->data));
  GST_OBJECT_UNLOCK (e);
  return found;
}

/* The nearest element upstream of @self that has the exposure property. */
GstElement *
find_upstream_source (GstElement * self, const std::string & exposure_name)
{
  GstPad *pad = first_sink_pad (self);
  int hops = 0;
  while (pad != NULL && hops++ < 64) {
    GstElement *e = upstream_element (pad);
    gst_object_unref (pad);
    pad = NULL;
    if (e == NULL)
      break;
    if (can_drive (e, exposure_name))
      return e;
    pad = first_sink_pad (e);
    gst_object_unref (e);
  }
  if (pad)
    gst_object_unref (pad);
  return NULL;
}

/* A property value found on the source, to be put back on stop. */
struct SavedProperty {
  GObject *owner = nullptr;     /* a reference */
  std::string name;
  GValue value = G_VALUE_INIT;
};

void
clear_saved (std::vector<SavedProperty> * saved)
{
  for (SavedProperty &p : *saved) {
    g_value_unset (&p.value);
    g_object_unref (p.owner);
  }
  saved->clear ();
}

/* Keeps a copy of @value as what @name of @obj is to be put back to. */
void
keep_saved (GObject * obj, const char *name, const GValue * value,
    std::vector<SavedProperty> * saved)
{
  SavedProperty s;
  s.owner = G_OBJECT (g_object_ref (obj));
  s.name = name;
  g_value_init (&s.value, G_VALUE_TYPE (value));
  g_value_copy (value, &s.value);
  saved->push_back (s);
}

/* Saves @p of @obj into @saved, when it can be read and written back. */
void
save_property (GObject * obj, GParamSpec * p, std::vector<SavedProperty> * saved)
{
  if (!(p->flags & G_PARAM_READABLE) || !(p->flags & G_PARAM_WRITABLE))
    return;
  GValue v = G_VALUE_INIT;
  g_value_init (&v, p->value_type);
  g_object_get_property (obj, p->name, &v);
  keep_saved (obj, p->name, &v, saved);
  g_value_unset (&v);
}

/* Sets a source's own auto mode off, whatever type the property has; what
 * it was goes into @saved when it changes. */
void
turn_off_auto (GObject * obj, const char *name, std::vector<SavedProperty> * saved)
{
  GParamSpec *p = g_object_class_find_property (G_OBJECT_GET_CLASS (obj), name);
  if (p == NULL || !(p->flags & G_PARAM_WRITABLE))
    return;
  GValue off = G_VALUE_INIT;
  g_value_init (&off, p->value_type);
  if (G_IS_PARAM_SPEC_BOOLEAN (p)) {
    g_value_set_boolean (&off, FALSE);
  } else if (G_IS_PARAM_SPEC_ENUM (p)) {
    GEnumClass *k = G_PARAM_SPEC_ENUM (p)->enum_class;
    GEnumValue *v = g_enum_get_value_by_nick (k, "off");
    if (v == NULL)
      v = g_enum_get_value_by_nick (k, "manual");
    if (v == NULL) {
      GST_WARNING_OBJECT (obj, "cannot turn %s off: no 'off' value", name);
      g_value_unset (&off);
      return;
    }
    g_value_set_enum (&off, v->value);
  } else {
    g_value_unset (&off);
    return;
  }
  GValue was = G_VALUE_INIT;
  g_value_init (&was, p->value_type);
  if (p->flags & G_PARAM_READABLE)
    g_object_get_property (obj, name, &was);
  if ((p->flags & G_PARAM_READABLE) && g_param_values_cmp (p, &was, &off) != 0)
    keep_saved (obj, name, &was, saved);
  g_value_unset (&was);
  g_object_set_property (obj, name, &off);
  g_value_unset (&off);
  GST_INFO_OBJECT (obj, "turned %s off", name);
}

/* v4l2's auto_exposure menu: 1 manual, 3 aperture priority (the UVC
 * default, put back when the user's controls did not say). */
constexpr int kV4l2AutoExposureManual = 1;
constexpr int kV4l2AutoExposureAperturePriority = 3;

}  // namespace

struct SourceActuator::Link {
  Link ()
  {
    g_mutex_init (&lock);
    g_cond_init (&cond);
    g_cond_init (&written_cond);
    g_cond_init (&done_cond);
  }
  ~Link ()
  {
    for (Axis &a : axes) {
      if (a.camera_source)
        g_object_unref (a.camera_source);
      if (a.target)
        g_object_unref (a.target);
    }
    clear_saved (&saved_auto);
    clear_saved (&saved_settings);
    if (saved_v4l2_controls)
      gst_structure_free (saved_v4l2_controls);
    if (source)
      gst_object_unref (source);
    if (self)
      gst_object_unref (self);
    g_cond_clear (&cond);
    g_cond_clear (&written_cond);
    g_cond_clear (&done_cond);
    g_mutex_clear (&lock);
  }
  Link (const Link &) = delete;
  Link & operator= (const Link &) = delete;

  void unref ()
  {
    if (g_atomic_int_dec_and_test (&refs))
      delete this;
  }

  /* Waits up to @timeout_us on written_cond until @done (called under the
   * lock) holds or the worker quits; TRUE then, FALSE on the timeout. */
  template <typename Done>
  gboolean wait_for (gint64 timeout_us, Done done)
  {
    const gint64 end = g_get_monotonic_time () + timeout_us;
    g_mutex_lock (&lock);
    while (!quit && !done ())
      if (!g_cond_wait_until (&written_cond, &lock, end))
        break;
    const gboolean held = quit || done ();
    g_mutex_unlock (&lock);
    return held;
  }

  /* The next request for the worker; the latest wins. */
  void post (const ExposureSettings & s)
  {
    g_mutex_lock (&lock);
    pending = s;
    has_pending = TRUE;
    g_cond_signal (&cond);
    g_mutex_unlock (&lock);
  }
  void prepare ();
  void prepare_v4l2 (AeSourceState * st);
  void write (const ExposureSettings & s);
  gboolean confirm (const ExposureSettings & s);
  void restore ();
  gboolean quitting ()
  {
    g_mutex_lock (&lock);
    const gboolean q = quit;
    g_mutex_unlock (&lock);
    return q;
  }

  gint refs = 2;                /* the actuator's and the worker's */
  GstElement *self = nullptr;   /* references: an abandoned worker */
  GstElement *source = nullptr; /* still uses both */
  Axis axes[N_AXES];
  gboolean is_aravis = FALSE;
  gboolean is_v4l2 = FALSE;
  gboolean restore_settings = FALSE;
  gboolean had_parent = FALSE;  /* was in a bin when attached */

  GMutex lock;
  GCond cond;
  GCond written_cond;           /* signalled on a write made, and once prepared */
  GCond done_cond;              /* signalled when the worker ends */
  gboolean writing = FALSE;
  gboolean quit = FALSE;
  gboolean abandoned = FALSE;   /* detach gave up waiting: put nothing back */
  gboolean finished = FALSE;
  const char *activity = "read";  /* what the worker is doing, for the warning */
  gboolean has_pending = FALSE;
  ExposureSettings pending;
  gboolean prepared = FALSE;
  gboolean prepared_taken = FALSE;
  gboolean unconfirmed = FALSE;
  gboolean warned_unconfirmed = FALSE;
  AeSourceState state;

  /* Found on the source by prepare(), put back by restore(). */
  std::vector<SavedProperty> saved_auto;
  std::vector<SavedProperty> saved_settings;
  gboolean saved_camera_exposure = FALSE;
  gboolean saved_camera_gain = FALSE;
  double camera_exposure_us = 0.0;
  double camera_gain = 0.0;
  gboolean v4l2_touched = FALSE;
  GstStructure *saved_v4l2_controls = nullptr;  /* the user's extra-controls */
  std::vector<std::pair<std::string, int>> v4l2_settings_back;
  std::vector<std::pair<std::string, int>> v4l2_auto_back;
};

namespace {

/* The application set the element's exposure, gain or focus: write it. */
void
on_element_setting (GObject * self, GParamSpec * pspec, gpointer data)
{
  (void) pspec;
  if (worker_writing)
    return;
  auto *l = static_cast<SourceActuator::Link *> (data);
  ExposureSettings s;
  g_object_get (self, "exposure", &s.exposure_us, "gain", &s.gain_db, "focus", &s.focus, NULL);
  l->post (s);
}

/* One axis's bounds and current value, in element units, into @st. */
void
set_axis_state (AeSourceState * st, int axis, double lo, double hi, double cur,
    gboolean has_cur)
{
  switch (axis) {
    case AXIS_EXPOSURE:
      st->bounds.exposure_min_us = std::fmax (lo, 1e-3);
      st->bounds.exposure_max_us = hi;
      st->current.exposure_us = cur;
      st->has_current_exposure = has_cur;
      break;
    case AXIS_GAIN:
      st->bounds.gain_min_db = lo;
      st->bounds.gain_max_db = hi;
      st->current.gain_db = cur;
      st->has_current_gain = has_cur;
      break;
    case AXIS_FOCUS:
      st->bounds.focus_min = lo;
      st->bounds.focus_max = hi;
      st->current.focus = cur;
      st->has_current_focus = has_cur;
      break;
  }
}

/* What AE_GAIN_UNITS_AUTO means for @l's source; anything else as asked. */
AeGainUnits
resolve_gain_units (AeGainUnits asked, const SourceActuator::Link * l,
    const SourceActuator::Axis & a)
{
  if (asked != AE_GAIN_UNITS_AUTO)
    return asked;
  if (l->is_v4l2 && !a.v4l2_control.empty ())
    return AE_GAIN_UNITS_RAW;   /* a V4L2 control's own units */
#ifdef HAVE_ARAVIS
  if (a.camera_source) {
    /* SFNC's Gain is in dB; a camera with only GainRaw counts in steps of
     * its own (arv_camera_set_gain writes whichever it has). */
    ArvCamera *camera = NULL;
    g_object_get (a.camera_source, "camera", &camera, NULL);
    gboolean has_db = TRUE;
    if (camera != NULL) {
      ArvDevice *device = arv_camera_get_device (camera);
      has_db = arv_device_get_feature (device, "Gain") != NULL
          || arv_device_get_feature (device, "GainAbs") != NULL;
      g_object_unref (camera);
    }
    return has_db ? AE_GAIN_UNITS_DB : AE_GAIN_UNITS_RAW;
  }
#endif
  return AE_GAIN_UNITS_DB;
}

void
unref_link (gpointer data, GClosure * closure)
{
  (void) closure;
  static_cast<SourceActuator::Link *> (data)->unref ();
}

}  // namespace

const char *
ae_gain_units_name (AeGainUnits units)
{
  switch (units) {
    case AE_GAIN_UNITS_DB: return "db";
    case AE_GAIN_UNITS_LINEAR: return "linear";
    case AE_GAIN_UNITS_RAW: return "raw";
    default: return "auto";
  }
}

SourceActuator::SourceActuator () = default;

SourceActuator::~SourceActuator ()
{
  detach ();
}

GstElement *
SourceActuator::source () const
{
  return link_ ? link_->source : NULL;
}

gboolean
SourceActuator::attach (GstElement * self, GstElement * source, const AeDriveNames & names,
    gboolean restore_settings, std::string * error)
{
  detach ();
  if (names.exposure.empty () && names.gain.empty () && names.focus.empty ()) {
    *error = "no exposure, gain or focus property to drive";
    return FALSE;
  }
  if (source != NULL) {
    gst_object_ref (source);
  } else {
    source = find_upstream_source (self, names.exposure);
    if (source == NULL) {
      *error = "no upstream element has a numeric \"" + names.exposure +
          "\" property (set 'source', 'source-name' or 'exposure-property')";
      return FALSE;
    }
  }

  Link *l = new Link ();
  l->self = GST_ELEMENT (gst_object_ref (self));
  l->source = source;
  l->restore_settings = restore_settings;
  GST_OBJECT_LOCK (source);
  l->had_parent = GST_OBJECT_PARENT (source) != NULL;
  GST_OBJECT_UNLOCK (source);
  l->is_aravis = g_str_equal (G_OBJECT_TYPE_NAME (source), "GstAravis");
  l->is_v4l2 = is_v4l2src (source);

  const std::string *wanted[N_AXES] = { &names.exposure, &names.gain, &names.focus };
  const char *self_names[N_AXES] = { "exposure", "gain", "focus" };
  description_.clear ();
  int bound = 0;
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = l->axes[i];
    a.self_property = self_names[i];
    if (wanted[i]->empty ())
      continue;
    if (!find_numeric_property (source, *wanted[i], &a.target, &a.pspec)) {
      if (l->is_v4l2) {
        /* v4l2src has no such property: the V4L2 control of that name. */
        a.target = G_OBJECT (gst_object_ref (source));
        a.pspec = g_object_class_find_property (G_OBJECT_GET_CLASS (source),
            "extra-controls");
        a.v4l2_control = *wanted[i];
        if (i == AXIS_EXPOSURE) {
          a.v4l2_control = "exposure_time_absolute";
          a.scale = 1.0 / kV4l2ExposureUnitUs;
        }
      } else {
        GST_WARNING_OBJECT (self, "%s has no numeric writable property \"%s\"; %s not driven",
            GST_OBJECT_NAME (source), wanted[i]->c_str (), self_names[i]);
        continue;
      }
    }
#ifdef HAVE_ARAVIS
    if (l->is_aravis && (i == AXIS_EXPOSURE || i == AXIS_GAIN)
        && g_str_equal (a.pspec->name, self_names[i]))
      a.camera_source = G_OBJECT (gst_object_ref (source));
#endif
    if (i == AXIS_GAIN)
      a.units = resolve_gain_units (names.gain_units, l, a);
    /* The application's own settings reach the camera through the worker
     * too: a write made on the caller's thread, inside the element's notify
     * emission, would hold every later notification of the element for as
     * long as the camera blocks (GObject does not emit notify recursively). */
    const std::string signal = std::string ("notify::") + a.self_property;
    g_atomic_int_inc (&l->refs);  /* the handler's, dropped after any emission in progress */
    a.notify_handler = g_signal_connect_data (self, signal.c_str (),
        G_CALLBACK (on_element_setting), l, unref_link, (GConnectFlags) 0);
    description_ += std::string (bound ? ", " : "") + a.self_property + " → " +
        GST_OBJECT_NAME (source) + "." + (a.v4l2_control.empty ()? a.pspec->name :
        "extra-controls/" + a.v4l2_control);
    if (i == AXIS_GAIN)
      description_ += std::string (" (") + ae_gain_units_name (a.units) + ")";
    bound++;
  }
  if (bound == 0) {
    *error = std::string ("none of the properties to drive exist on ") +
        GST_OBJECT_NAME (source);
    description_.clear ();
    l->refs = 1;
    l->unref ();
    return FALSE;
  }
  link_ = l;
  thread_ = g_thread_new ("ae-actuator", worker_main, l);
  return TRUE;
}

void
SourceActuator::detach ()
{
  Link *l = link_;
  if (l == NULL)
    return;
  link_ = NULL;
  description_.clear ();

  const gint64 end = g_get_monotonic_time () + kDetachTimeoutUs;
  g_mutex_lock (&l->lock);
  l->quit = TRUE;
  g_cond_broadcast (&l->written_cond);
  g_cond_signal (&l->cond);
  while (!l->finished)
    if (!g_cond_wait_until (&l->done_cond, &l->lock, end))
      break;
  const gboolean finished = l->finished;
  const char *activity = l->activity;
  if (!finished)
    l->abandoned = TRUE;
  g_mutex_unlock (&l->lock);

  if (finished) {
    g_thread_join (thread_);
  } else {
    /* The camera has not answered: waiting longer would hold the pipeline's
     * state change (for good, for a camera unplugged mid-write). */
    g_thread_unref (thread_);
    GST_ELEMENT_WARNING (l->self, RESOURCE, SETTINGS,
        ("%s did not answer within %d ms while its settings were being %s; stopping "
            "without waiting for it. Its auto modes and settings are not put back.",
            GST_OBJECT_NAME (l->source), (int) (kDetachTimeoutUs / 1000), activity), (NULL));
  }
  thread_ = NULL;

  /* No later change of the element's properties reaches the camera. */
  for (Axis &a : l->axes) {
    if (a.notify_handler)
      g_signal_handler_disconnect (l->self, a.notify_handler);
    a.notify_handler = 0;
  }
  l->unref ();
}

gboolean
SourceActuator::source_replaced (GstElement * self, const std::string & exposure_name)
{
  if (link_ == NULL)
    return FALSE;
  GstElement *now = find_upstream_source (self, exposure_name);
  const gboolean replaced = now != link_->source;
  if (now)
    gst_object_unref (now);
  return replaced;
}

gboolean
SourceActuator::source_removed () const
{
  if (link_ == NULL || !link_->had_parent)
    return FALSE;
  GST_OBJECT_LOCK (link_->source);
  const gboolean removed = GST_OBJECT_PARENT (link_->source) == NULL;
  GST_OBJECT_UNLOCK (link_->source);
  return removed;
}

void
SourceActuator::submit (const ExposureSettings & settings)
{
  if (link_ != NULL)
    link_->post (settings);
}

gboolean
SourceActuator::wait_written (gint64 timeout_us)
{
  Link *l = link_;
  return l == NULL || l->wait_for (timeout_us, [l] { return !l->has_pending && !l->writing; });
}

gboolean
SourceActuator::wait_prepared (gint64 timeout_us)
{
  Link *l = link_;
  return l == NULL || l->wait_for (timeout_us, [l] { return (bool) l->prepared; });
}

gboolean
SourceActuator::take_prepared (AeSourceState * state)
{
  Link *l = link_;
  if (l == NULL)
    return FALSE;
  g_mutex_lock (&l->lock);
  gboolean now = l->prepared && !l->prepared_taken;
  if (now) {
    *state = l->state;
    l->prepared_taken = TRUE;
  }
  g_mutex_unlock (&l->lock);
  return now;
}

gboolean
SourceActuator::take_unconfirmed ()
{
  Link *l = link_;
  if (l == NULL)
    return FALSE;
  g_mutex_lock (&l->lock);
  gboolean was = l->unconfirmed;
  l->unconfirmed = FALSE;
  g_mutex_unlock (&l->lock);
  return was;
}

/* Runs on the worker: may block on the camera. */
void
SourceActuator::Link::prepare ()
{
  AeSourceState st;
  GObject *src = G_OBJECT (source);
  st.drives_exposure = axes[AXIS_EXPOSURE].target != NULL;
  st.drives_gain = axes[AXIS_GAIN].target != NULL;
  st.drives_focus = axes[AXIS_FOCUS].target != NULL;

  /* As found, before anything is changed. aravissrc's exposure and gain
   * are the camera's (below); its properties hold only the last request. */
  for (Axis &a : axes)
    if (a.target && a.v4l2_control.empty () && !a.camera_source)
      save_property (a.target, a.pspec, &saved_settings);

  /* The source's own loop would fight ours: off on the source and on
   * every child object a driven property lives on. */
  GObject *owners[1 + N_AXES] = { src, NULL, NULL, NULL };
  for (int i = 0; i < N_AXES; i++)
    if (axes[i].target && axes[i].target != src)
      owners[1 + i] = axes[i].target;
  for (int i = 0; i < 1 + N_AXES; i++) {
    if (owners[i] == NULL || (i > 1 && owners[i] == owners[i - 1]))
      continue;
    turn_off_auto (owners[i], "exposure-auto", &saved_auto);
    turn_off_auto (owners[i], "gain-auto", &saved_auto);
    turn_off_auto (owners[i], "auto-exposure", &saved_auto);
  }
  if (is_v4l2)
    prepare_v4l2 (&st);

  /* Bounds of the generic properties' ranges, in element units. */
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes[i];
    if (a.target == NULL || !a.v4l2_control.empty ())
      continue;
    double lo, hi, cur = 0.0;
    numeric_range (a.pspec, &lo, &hi);
    lo = from_source (a, lo);
    hi = from_source (a, hi);
    gboolean has_cur = get_numeric (a.target, a.pspec, &cur);
    set_axis_state (&st, i, lo, hi, from_source (a, cur), has_cur);
  }
  /* aravissrc's property ranges (−1..1e8) mean nothing, and reading its
   * properties returns the last request: ask the camera itself. */
  if (is_aravis) {
    /* Without do-timestamp, aravissrc stamps frames with camera time since
     * acquisition started and its base class holds each one until then: they
     * arrive late by however long the pipeline took to reach PLAYING, a
     * number of frames no control-delay can describe. */
    if (!gst_base_src_get_do_timestamp (GST_BASE_SRC (source)))
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
          ("aravissrc runs without do-timestamp=true: its frames arrive a varying number of "
              "frames late, so they cannot be paired with the settings they were taken "
              "with. Set do-timestamp=true on aravissrc."), (NULL));
#ifdef HAVE_ARAVIS
    ArvCamera *camera = NULL;
    g_object_get (src, "camera", &camera, NULL);
    if (camera != NULL) {
      GError *err = NULL;
      double lo = 0, hi = 0;
      arv_camera_get_exposure_time_bounds (camera, &lo, &hi, &err);
      if (err == NULL) {
        st.bounds.exposure_min_us = std::fmax (lo, 1e-3);
        st.bounds.exposure_max_us = hi;
        double e = arv_camera_get_exposure_time (camera, &err);
        if (err == NULL) {
          st.current.exposure_us = e;
          st.has_current_exposure = TRUE;
        }
      }
      g_clear_error (&err);
      arv_camera_get_gain_bounds (camera, &lo, &hi, &err);
      if (err == NULL) {
        st.bounds.gain_min_db = lo;
        st.bounds.gain_max_db = hi;
        double g = arv_camera_get_gain (camera, &err);
        if (err == NULL) {
          st.current.gain_db = g;
          st.has_current_gain = TRUE;
        }
      }
      if (err != NULL)
        GST_WARNING_OBJECT (self, "reading camera bounds: %s", err->message);
      g_clear_error (&err);
      g_object_unref (camera);
      saved_camera_exposure = st.has_current_exposure && axes[AXIS_EXPOSURE].camera_source;
      camera_exposure_us = st.current.exposure_us;
      saved_camera_gain = st.has_current_gain && axes[AXIS_GAIN].camera_source;
      camera_gain = st.current.gain_db;
    } else {
      GST_WARNING_OBJECT (self, "aravissrc has no camera yet; using property ranges");
    }
#else
    GST_WARNING_OBJECT (self, "built without Aravis: camera bounds unknown");
#endif
  }

  g_mutex_lock (&lock);
  state = st;
  prepared = TRUE;
  g_cond_broadcast (&written_cond);
  g_mutex_unlock (&lock);
}

/*
 * v4l2src: each axis driven through a V4L2 control has its auto mode set to
 * manual, and the device's ranges and values are read where v4l2src has it
 * open. What each control was goes into v4l2_*_back, for restore(): the
 * device's value, else the one in the user's extra-controls, else (auto
 * modes only) the UVC default.
 */
void
SourceActuator::Link::prepare_v4l2 (AeSourceState * st)
{
  struct AutoMode {
    int axis;
    const char *control;
    int manual;
    int otherwise;
  };
  const AutoMode modes[] = {
    {AXIS_EXPOSURE, "auto_exposure", kV4l2AutoExposureManual, kV4l2AutoExposureAperturePriority},
    {AXIS_GAIN, "gain_automatic", 0, 1},
    {AXIS_FOCUS, "focus_automatic_continuous", 0, 1},
  };
  const gboolean device = ae_v4l2_has_device (source);
  GstStructure *controls = NULL;
  g_object_get (source, "extra-controls", &controls, NULL);
  if (controls == NULL)
    controls = gst_structure_new_empty ("controls");
  saved_v4l2_controls = gst_structure_copy (controls);
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes[i];
    if (a.v4l2_control.empty ())
      continue;
    AeV4l2Control c;
    const gboolean known = ae_v4l2_query_control (source, a.v4l2_control.c_str (), &c);
    if (device && !known && i != AXIS_EXPOSURE) {
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
          ("%s's device has no V4L2 control '%s': %s is not driven.", GST_OBJECT_NAME (source),
              a.v4l2_control.c_str (), a.self_property), (NULL));
      a.target_dropped = TRUE;  /* read by this worker only */
      continue;
    }
    int found = 0;
    if (known)
      v4l2_settings_back.emplace_back (a.v4l2_control, (int) c.value);
    else if (gst_structure_get_int (saved_v4l2_controls, a.v4l2_control.c_str (), &found))
      v4l2_settings_back.emplace_back (a.v4l2_control, found);
    if (!known && i != AXIS_EXPOSURE) {
      /* No range to read: the user's limits alone bound it. */
      constexpr double kUnknown = 1e9;
      if (i == AXIS_GAIN) {
        st->bounds.gain_min_db = -kUnknown;
        st->bounds.gain_max_db = kUnknown;
      } else {
        st->bounds.focus_min = -kUnknown;
        st->bounds.focus_max = kUnknown;
        GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
            ("The range of %s's V4L2 control '%s' cannot be read (no device open): focus-min "
                "and focus-max alone bound the focus.", GST_OBJECT_NAME (source),
                a.v4l2_control.c_str ()), (NULL));
      }
    }
    if (known)
      set_axis_state (st, i, from_source (a, c.minimum), from_source (a, c.maximum),
          from_source (a, c.value), TRUE);
    for (const AutoMode &m : modes) {
      if (m.axis != i)
        continue;
      AeV4l2Control mode;
      int was = m.otherwise;
      if (ae_v4l2_query_control (source, m.control, &mode))
        was = (int) mode.value;
      else if (device)
        continue;   /* the device has no such mode */
      else
        gst_structure_get_int (saved_v4l2_controls, m.control, &was);
      v4l2_auto_back.emplace_back (m.control, was);
      gst_structure_set (controls, m.control, G_TYPE_INT, m.manual, NULL);
    }
  }
  g_object_set (source, "extra-controls", controls, NULL);
  gst_structure_free (controls);
  v4l2_touched = TRUE;
  st->drives_gain = axes[AXIS_GAIN].target != NULL && !axes[AXIS_GAIN].target_dropped;
  st->drives_focus = axes[AXIS_FOCUS].target != NULL && !axes[AXIS_FOCUS].target_dropped;
}

/* Runs on the worker when it stops: the camera as it was found. Settings
 * first, then the auto modes, which may take over from them. */
void
SourceActuator::Link::restore ()
{
  if (restore_settings) {
    for (SavedProperty &p : saved_settings)
      g_object_set_property (p.owner, p.name.c_str (), &p.value);
#ifdef HAVE_ARAVIS
    if (saved_camera_exposure || saved_camera_gain) {
      ArvCamera *camera = NULL;
      g_object_get (source, "camera", &camera, NULL);
      if (camera != NULL) {
        GError *err = NULL;
        if (saved_camera_exposure)
          arv_camera_set_exposure_time (camera, camera_exposure_us, &err);
        if (err == NULL && saved_camera_gain)
          arv_camera_set_gain (camera, camera_gain, &err);
        g_object_unref (camera);
        if (err != NULL) {
          /* A camera that does not take this will not take the rest:
           * every further write would wait out its timeout too. */
          GST_WARNING_OBJECT (self, "not putting the camera back: %s", err->message);
          g_error_free (err);
          return;
        }
      }
    }
#endif
  }
  for (SavedProperty &p : saved_auto)
    g_object_set_property (p.owner, p.name.c_str (), &p.value);
  if (v4l2_touched) {
    /* The user's controls, with what prepare_v4l2() found: a control
     * nothing says anything about keeps what was written last. */
    GstStructure *controls = gst_structure_copy (saved_v4l2_controls);
    if (restore_settings)
      for (const auto &c : v4l2_settings_back)
        gst_structure_set (controls, c.first.c_str (), G_TYPE_INT, c.second, NULL);
    for (const auto &c : v4l2_auto_back)
      gst_structure_set (controls, c.first.c_str (), G_TYPE_INT, c.second, NULL);
    g_object_set (source, "extra-controls", controls, NULL);
    gst_structure_free (controls);
  }
  GST_INFO_OBJECT (self, "put back %s's auto modes%s", GST_OBJECT_NAME (source),
      restore_settings ? " and settings" : "");
}

/*
 * Runs on the worker after a write: does the source hold what was written?
 * A camera may drop a write (busy, not answering) or keep a narrower range
 * than its property claims; the element repeats a standing request only
 * when this says it did not stick, so a dropped write at the limit would
 * otherwise never be made again.
 */
gboolean
SourceActuator::Link::confirm (const ExposureSettings & s)
{
  const double wanted[N_AXES] = { s.exposure_us, s.gain_db, s.focus };
  gboolean ok = TRUE;
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes[i];
    if (a.camera_source) {
      if (a.camera_write_failed)
        ok = FALSE;
      continue;
    }
    if (a.target == NULL || !a.v4l2_control.empty () || !(a.pspec->flags & G_PARAM_READABLE))
      continue;
    /* The value as the source's type holds it (clamped, rounded), against
     * what it reads back. */
    GValue want = G_VALUE_INIT, want_d = G_VALUE_INIT;
    g_value_init (&want, a.pspec->value_type);
    g_value_init (&want_d, G_TYPE_DOUBLE);
    set_numeric (&want, a.pspec, to_source (a, wanted[i]));
    g_value_transform (&want, &want_d);
    const double w = g_value_get_double (&want_d);
    g_value_unset (&want);
    g_value_unset (&want_d);
    double got = 0.0;
    if (!get_numeric (a.target, a.pspec, &got))
      continue;
    if (std::fabs (got - w) <= 1e-3 * std::fmax (std::fabs (w), 1.0))
      continue;
    ok = FALSE;
    g_mutex_lock (&lock);
    const gboolean warn = !warned_unconfirmed;
    warned_unconfirmed = TRUE;
    g_mutex_unlock (&lock);
    if (warn)
      GST_ELEMENT_WARNING (self, RESOURCE, SETTINGS,
          ("%s does not keep the %s written: %s was set to %g and reads back %g. The "
              "request is written again with every frame until it holds.",
              GST_OBJECT_NAME (source), a.self_property, a.pspec->name, w, got), (NULL));
  }
  return ok;
}

gboolean
SourceActuator::in_worker ()
{
  return worker_writing;
}

void
SourceActuator::Link::write (const ExposureSettings & s)
{
  /* The element's properties show the request (not an application
   * setting: in_worker); then each driven axis is written, one at a time,
   * so a worker abandoned in a blocked write writes nothing more once the
   * camera returns. */
  worker_writing = TRUE;
  g_object_set (self, "exposure", s.exposure_us, "gain", s.gain_db, "focus", s.focus, NULL);
  worker_writing = FALSE;
  const double wanted[N_AXES] = { s.exposure_us, s.gain_db, s.focus };
  for (int i = 0; i < N_AXES && !quitting (); i++) {
    Axis &a = axes[i];
    if (a.target == NULL || a.target_dropped)
      continue;
#ifdef HAVE_ARAVIS
    if (a.camera_source) {
      write_to_arv_camera (self, &a, wanted[i]);
      continue;
    }
#endif
    write_to_source (&a, wanted[i]);
  }
}

gpointer
SourceActuator::worker_main (gpointer data)
{
  auto *l = static_cast<Link *> (data);
  l->prepare ();
  g_mutex_lock (&l->lock);
  for (;;) {
    while (!l->quit && !l->has_pending)
      g_cond_wait (&l->cond, &l->lock);
    if (l->quit)
      break;
    ExposureSettings s = l->pending;
    l->has_pending = FALSE;
    l->writing = TRUE;
    l->activity = "written";
    g_mutex_unlock (&l->lock);
    l->write (s);
    const gboolean held = l->confirm (s);
    g_mutex_lock (&l->lock);
    l->writing = FALSE;
    g_cond_broadcast (&l->written_cond);
    /* A newer request supersedes this one; otherwise ask to write it again. */
    if (!held && !l->has_pending)
      l->unconfirmed = TRUE;
  }
  const gboolean put_back = !l->abandoned;
  l->activity = "put back";
  g_mutex_unlock (&l->lock);
  if (put_back)
    l->restore ();
  g_mutex_lock (&l->lock);
  l->finished = TRUE;
  g_cond_broadcast (&l->done_cond);
  g_mutex_unlock (&l->lock);
  l->unref ();
  return NULL;
}
