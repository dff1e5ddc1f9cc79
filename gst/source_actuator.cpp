/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "source_actuator.h"

#include <cmath>
#include <cstring>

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
  const char *v4l2_control = nullptr;   /* set: written into extra-controls */
  GBinding *binding = nullptr;
  /* aravissrc exposure/gain: written to its ArvCamera, not its property. */
  gulong camera_handler = 0;
  GObject *source = nullptr;            /* the aravissrc, for its camera */
  gint camera_write_failed = 0;         /* atomic: the camera refused the last write */
};

namespace {

enum { AXIS_EXPOSURE, AXIS_GAIN, AXIS_FOCUS, N_AXES };

thread_local gboolean worker_writing = FALSE;

/* v4l2's exposure_time_absolute counts 100 µs units. */
constexpr double kV4l2ExposureUnitUs = 100.0;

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

gboolean
transform_to_source (GBinding * binding, const GValue * from, GValue * to, gpointer data)
{
  (void) binding;
  auto *axis = static_cast<SourceActuator::Axis *> (data);
  const double v = g_value_get_double (from) * axis->scale;

  if (axis->v4l2_control) {
    /* Keep the user's other controls; only this one changes. */
    GstStructure *controls = NULL;
    g_object_get (axis->target, "extra-controls", &controls, NULL);
    if (controls == NULL)
      controls = gst_structure_new_empty ("controls");
    gst_structure_set (controls, axis->v4l2_control, G_TYPE_INT,
        (gint) std::lround (std::fmax (v, 1.0)), NULL);
    g_value_take_boxed (to, controls);
    return TRUE;
  }
  set_numeric (to, axis->pspec, v);
  return TRUE;
}

#ifdef HAVE_ARAVIS
/*
 * Stands in for the binding on aravissrc's exposure and gain: aravissrc holds
 * its object lock in create() for the whole wait for the next frame, and its
 * set_property takes that lock, so a property write lands one or two frames
 * late, at random. The ArvCamera itself is not behind that lock: writing to
 * it takes effect on the next frame the camera starts.
 */
void
write_to_arv_camera (GObject * self, GParamSpec * pspec, gpointer data)
{
  auto *axis = static_cast<SourceActuator::Axis *> (data);
  double v = 0.0;
  g_object_get (self, pspec->name, &v, NULL);
  v *= axis->scale;
  ArvCamera *camera = NULL;
  g_object_get (axis->source, "camera", &camera, NULL);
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
  /* Seen by the worker once its write returns: the write is retried. */
  g_atomic_int_set (&axis->camera_write_failed, err != NULL);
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

/* Sets a source's own auto mode off, whatever type the property has. */
void
turn_off_auto (GObject * obj, const char *name)
{
  GParamSpec *p = g_object_class_find_property (G_OBJECT_GET_CLASS (obj), name);
  if (p == NULL || !(p->flags & G_PARAM_WRITABLE))
    return;
  if (G_IS_PARAM_SPEC_BOOLEAN (p)) {
    g_object_set (obj, name, FALSE, NULL);
  } else if (G_IS_PARAM_SPEC_ENUM (p)) {
    GEnumClass *k = G_PARAM_SPEC_ENUM (p)->enum_class;
    GEnumValue *off = g_enum_get_value_by_nick (k, "off");
    if (off == NULL)
      off = g_enum_get_value_by_nick (k, "manual");
    if (off != NULL)
      g_object_set (obj, name, off->value, NULL);
    else
      GST_WARNING_OBJECT (obj, "cannot turn %s off: no 'off' value", name);
    return;
  } else {
    return;
  }
  GST_INFO_OBJECT (obj, "turned %s off", name);
}

}  // namespace

SourceActuator::SourceActuator ()
{
  g_mutex_init (&lock_);
  g_cond_init (&cond_);
  g_cond_init (&written_cond_);
  axes_ = new Axis[N_AXES];
}

SourceActuator::~SourceActuator ()
{
  detach ();
  delete[] axes_;
  g_cond_clear (&cond_);
  g_cond_clear (&written_cond_);
  g_mutex_clear (&lock_);
}

gboolean
SourceActuator::attach (GstElement * self, GstElement * source, const AeDriveNames & names,
    std::string * error)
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

  self_ = self;
  source_ = source;
  is_aravis_ = g_str_equal (G_OBJECT_TYPE_NAME (source), "GstAravis");
  is_v4l2_ = is_v4l2src (source);

  const std::string *wanted[N_AXES] = { &names.exposure, &names.gain, &names.focus };
  const char *self_names[N_AXES] = { "exposure", "gain", "focus" };
  description_.clear ();
  int bound = 0;
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes_[i];
    a = Axis ();
    a.self_property = self_names[i];
    if (wanted[i]->empty ())
      continue;
    if (!find_numeric_property (source, *wanted[i], &a.target, &a.pspec)) {
      if (is_v4l2_ && i == AXIS_EXPOSURE) {
        a.target = G_OBJECT (gst_object_ref (source));
        a.pspec = g_object_class_find_property (G_OBJECT_GET_CLASS (source),
            "extra-controls");
        a.v4l2_control = "exposure_time_absolute";
        a.scale = 1.0 / kV4l2ExposureUnitUs;
      } else {
        GST_WARNING_OBJECT (self, "%s has no numeric writable property \"%s\"; %s not driven",
            GST_OBJECT_NAME (source), wanted[i]->c_str (), self_names[i]);
        continue;
      }
    }
#ifdef HAVE_ARAVIS
    if (is_aravis_ && (i == AXIS_EXPOSURE || i == AXIS_GAIN)
        && g_str_equal (a.pspec->name, self_names[i])) {
      a.source = G_OBJECT (gst_object_ref (source));
      std::string signal = std::string ("notify::") + a.self_property;
      a.camera_handler = g_signal_connect (self, signal.c_str (),
          G_CALLBACK (write_to_arv_camera), &a);
    } else
#endif
    a.binding = g_object_bind_property_full (self, a.self_property, a.target,
        a.pspec->name, G_BINDING_DEFAULT, transform_to_source, NULL, &a, NULL);
    description_ += std::string (bound ? ", " : "") + a.self_property + " → " +
        GST_OBJECT_NAME (source) + "." + (a.v4l2_control ? "extra-controls/" : "") +
        (a.v4l2_control ? a.v4l2_control : a.pspec->name);
    bound++;
  }
  if (bound == 0) {
    *error = std::string ("none of the properties to drive exist on ") +
        GST_OBJECT_NAME (source);
    detach ();
    return FALSE;
  }

  g_mutex_lock (&lock_);
  quit_ = FALSE;
  has_pending_ = FALSE;
  prepared_ = FALSE;
  prepared_taken_ = FALSE;
  unconfirmed_ = FALSE;
  warned_unconfirmed_ = FALSE;
  g_mutex_unlock (&lock_);
  thread_ = g_thread_new ("ae-actuator", worker_main, this);
  return TRUE;
}

void
SourceActuator::detach ()
{
  if (thread_ != NULL) {
    g_mutex_lock (&lock_);
    quit_ = TRUE;
    g_cond_broadcast (&written_cond_);
    g_cond_signal (&cond_);
    g_mutex_unlock (&lock_);
    g_thread_join (thread_);
    thread_ = NULL;
  }
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes_[i];
    if (a.binding)
      g_binding_unbind (a.binding);
    if (a.camera_handler)
      g_signal_handler_disconnect (self_, a.camera_handler);
    if (a.source)
      g_object_unref (a.source);
    if (a.target)
      g_object_unref (a.target);
    a = Axis ();
  }
  if (source_ != NULL)
    gst_object_unref (source_);
  source_ = NULL;
  self_ = NULL;
  description_.clear ();
}

gboolean
SourceActuator::source_replaced (GstElement * self, const std::string & exposure_name)
{
  if (source_ == NULL)
    return FALSE;
  GstElement *now = find_upstream_source (self, exposure_name);
  const gboolean replaced = now != source_;
  if (now)
    gst_object_unref (now);
  return replaced;
}

void
SourceActuator::submit (const ExposureSettings & settings)
{
  g_mutex_lock (&lock_);
  pending_ = settings;
  has_pending_ = TRUE;
  g_cond_signal (&cond_);
  g_mutex_unlock (&lock_);
}

gboolean
SourceActuator::wait_written (gint64 timeout_us)
{
  const gint64 end = g_get_monotonic_time () + timeout_us;
  g_mutex_lock (&lock_);
  gboolean done = TRUE;
  while (thread_ != NULL && !quit_ && (has_pending_ || writing_))
    if (!g_cond_wait_until (&written_cond_, &lock_, end)) {
      done = !has_pending_ && !writing_;
      break;
    }
  g_mutex_unlock (&lock_);
  return done;
}

gboolean
SourceActuator::take_prepared (AeSourceState * state)
{
  g_mutex_lock (&lock_);
  gboolean now = prepared_ && !prepared_taken_;
  if (now) {
    *state = state_;
    prepared_taken_ = TRUE;
  }
  g_mutex_unlock (&lock_);
  return now;
}

/* Runs on the worker: may block on the camera. */
void
SourceActuator::prepare ()
{
  AeSourceState st;
  GObject *src = G_OBJECT (source_);
  st.drives_exposure = axes_[AXIS_EXPOSURE].target != NULL;
  st.drives_gain = axes_[AXIS_GAIN].target != NULL;
  st.drives_focus = axes_[AXIS_FOCUS].target != NULL;

  /* The source's own loop would fight ours: off on the source and on
   * every child object a driven property lives on. */
  GObject *owners[1 + N_AXES] = { src, NULL, NULL, NULL };
  for (int i = 0; i < N_AXES; i++)
    if (axes_[i].target && axes_[i].target != src)
      owners[1 + i] = axes_[i].target;
  for (int i = 0; i < 1 + N_AXES; i++) {
    if (owners[i] == NULL || (i > 1 && owners[i] == owners[i - 1]))
      continue;
    turn_off_auto (owners[i], "exposure-auto");
    turn_off_auto (owners[i], "gain-auto");
    turn_off_auto (owners[i], "auto-exposure");
  }
  if (is_v4l2_ && axes_[AXIS_EXPOSURE].v4l2_control) {
    GstStructure *controls = NULL;
    g_object_get (src, "extra-controls", &controls, NULL);
    if (controls == NULL)
      controls = gst_structure_new_empty ("controls");
    gst_structure_set (controls, "auto_exposure", G_TYPE_INT, 1 /* manual */ , NULL);
    g_object_set (src, "extra-controls", controls, NULL);
    gst_structure_free (controls);
  }

  /* Bounds of the generic properties' ranges, in element units. */
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes_[i];
    if (a.target == NULL || a.v4l2_control)
      continue;
    double lo, hi, cur = 0.0;
    numeric_range (a.pspec, &lo, &hi);
    lo /= a.scale;
    hi /= a.scale;
    gboolean has_cur = get_numeric (a.target, a.pspec, &cur);
    cur /= a.scale;
    switch (i) {
      case AXIS_EXPOSURE:
        st.bounds.exposure_min_us = std::fmax (lo, 1e-3);
        st.bounds.exposure_max_us = hi;
        st.current.exposure_us = cur;
        st.has_current_exposure = has_cur;
        break;
      case AXIS_GAIN:
        st.bounds.gain_min_db = lo;
        st.bounds.gain_max_db = hi;
        st.current.gain_db = cur;
        st.has_current_gain = has_cur;
        break;
      case AXIS_FOCUS:
        st.bounds.focus_min = lo;
        st.bounds.focus_max = hi;
        st.current.focus = cur;
        st.has_current_focus = has_cur;
        break;
    }
  }
  /* aravissrc's property ranges (−1..1e8) mean nothing, and reading its
   * properties returns the last request: ask the camera itself. */
  if (is_aravis_) {
    /* Without do-timestamp, aravissrc stamps frames with camera time since
     * acquisition started and its base class holds each one until then: they
     * arrive late by however long the pipeline took to reach PLAYING, a
     * number of frames no control-delay can describe. */
    if (!gst_base_src_get_do_timestamp (GST_BASE_SRC (source_)))
      GST_ELEMENT_WARNING (self_, RESOURCE, SETTINGS,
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
        GST_WARNING_OBJECT (self_, "reading camera bounds: %s", err->message);
      g_clear_error (&err);
      g_object_unref (camera);
    } else {
      GST_WARNING_OBJECT (self_, "aravissrc has no camera yet; using property ranges");
    }
#else
    GST_WARNING_OBJECT (self_, "built without Aravis: camera bounds unknown");
#endif
  }

  g_mutex_lock (&lock_);
  state_ = st;
  prepared_ = TRUE;
  g_mutex_unlock (&lock_);
}

gboolean
SourceActuator::take_unconfirmed ()
{
  g_mutex_lock (&lock_);
  gboolean was = unconfirmed_;
  unconfirmed_ = FALSE;
  g_mutex_unlock (&lock_);
  return was;
}

/*
 * Runs on the worker after a write: does the source hold what was written?
 * A camera may drop a write (busy, not answering) or keep a narrower range
 * than its property claims; the element repeats a standing request only
 * when this says it did not stick, so a dropped write at the limit would
 * otherwise never be made again.
 */
gboolean
SourceActuator::confirm (const ExposureSettings & s)
{
  const double wanted[N_AXES] = { s.exposure_us, s.gain_db, s.focus };
  gboolean ok = TRUE;
  for (int i = 0; i < N_AXES; i++) {
    Axis &a = axes_[i];
    if (a.camera_handler && g_atomic_int_get (&a.camera_write_failed)) {
      ok = FALSE;
      continue;
    }
    if (a.binding == NULL || a.v4l2_control || !(a.pspec->flags & G_PARAM_READABLE))
      continue;
    /* The value as the source's type holds it (clamped, rounded), against
     * what it reads back. */
    GValue want = G_VALUE_INIT, want_d = G_VALUE_INIT;
    g_value_init (&want, a.pspec->value_type);
    g_value_init (&want_d, G_TYPE_DOUBLE);
    set_numeric (&want, a.pspec, wanted[i] * a.scale);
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
    g_mutex_lock (&lock_);
    const gboolean warn = !warned_unconfirmed_;
    warned_unconfirmed_ = TRUE;
    g_mutex_unlock (&lock_);
    if (warn)
      GST_ELEMENT_WARNING (self_, RESOURCE, SETTINGS,
          ("%s does not keep the %s written: %s was set to %g and reads back %g. The "
              "request is written again with every frame until it holds.",
              GST_OBJECT_NAME (source_), a.self_property, a.pspec->name, w, got), (NULL));
  }
  return ok;
}

gboolean
SourceActuator::in_worker ()
{
  return worker_writing;
}

void
SourceActuator::write (const ExposureSettings & s)
{
  worker_writing = TRUE;
  /* Through the element's own properties: the bindings convert and write.
   * A property that already holds the value does not notify, yet the
   * source may differ from it (it had its own value when it was bound), so
   * that one is notified by hand. */
  ExposureSettings before;
  g_object_get (self_, "exposure", &before.exposure_us, "gain", &before.gain_db, "focus",
      &before.focus, NULL);
  g_object_set (self_, "exposure", s.exposure_us, "gain", s.gain_db, "focus", s.focus, NULL);
  const double wanted[N_AXES] = { s.exposure_us, s.gain_db, s.focus };
  const double had[N_AXES] = { before.exposure_us, before.gain_db, before.focus };
  for (int i = 0; i < N_AXES; i++)
    if ((axes_[i].binding || axes_[i].camera_handler) && wanted[i] == had[i])
      g_object_notify (G_OBJECT (self_), axes_[i].self_property);
  worker_writing = FALSE;
}

gpointer
SourceActuator::worker_main (gpointer data)
{
  auto *self = static_cast<SourceActuator *> (data);
  self->prepare ();
  g_mutex_lock (&self->lock_);
  for (;;) {
    while (!self->quit_ && !self->has_pending_)
      g_cond_wait (&self->cond_, &self->lock_);
    if (self->quit_)
      break;
    ExposureSettings s = self->pending_;
    self->has_pending_ = FALSE;
    self->writing_ = TRUE;
    g_mutex_unlock (&self->lock_);
    self->write (s);
    const gboolean held = self->confirm (s);
    g_mutex_lock (&self->lock_);
    self->writing_ = FALSE;
    g_cond_broadcast (&self->written_cond_);
    /* A newer request supersedes this one; otherwise ask to write it again. */
    if (!held && !self->has_pending_)
      self->unconfirmed_ = TRUE;
  }
  g_mutex_unlock (&self->lock_);
  return NULL;
}
