/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

#include <gst/gst.h>

#include "autoexposure/exposure_settings.h"

/* The unit a source's gain is written in; the controllers compute in dB. */
enum AeGainUnits {
  AE_GAIN_UNITS_AUTO,    /* by source: see SourceActuator::attach */
  AE_GAIN_UNITS_DB,      /* written as the dB value */
  AE_GAIN_UNITS_LINEAR,  /* written as the factor 10^(dB/20) */
  AE_GAIN_UNITS_RAW,     /* the source's own units, written unconverted */
};

/* Which source property each axis drives (empty = do not drive), and how. */
struct AeDriveNames {
  std::string exposure;
  std::string gain;
  std::string focus;
  AeGainUnits gain_units = AE_GAIN_UNITS_AUTO;
};

/* "db", "linear", "raw" ("auto" before a source resolves it). */
const char *ae_gain_units_name (AeGainUnits units);

/* What the source reported once it was prepared (auto off, bounds read). */
struct AeSourceState {
  autoexposure::ExposureLimits bounds;
  autoexposure::ExposureSettings current;
  gboolean has_current_exposure = FALSE;
  gboolean has_current_gain = FALSE;
  gboolean has_current_focus = FALSE;
  /* Which axes are bound to a source property at all. */
  gboolean drives_exposure = FALSE;
  gboolean drives_gain = FALSE;
  gboolean drives_focus = FALSE;
  AeGainUnits gain_units = AE_GAIN_UNITS_DB;  /* as resolved for this source */
};

/*
 * Drives a camera source: finds it, binds the autoexposure element's own
 * `exposure`, `gain` and `focus` properties to the source's properties
 * (with unit transforms), turns the source's own auto-exposure off, reads
 * its real bounds, and writes new settings on a worker thread: camera
 * sources such as aravissrc hold their object lock while waiting for a
 * frame, so a write can block for a frame period or longer. The streaming
 * thread only ever posts the latest request.
 *
 * Each attachment is a Link shared by the actuator and its worker, so a
 * worker stuck in a camera write can be left behind on detach: it keeps
 * the element and the camera alive until the write returns, then ends.
 */
class SourceActuator
{
public:
  /* How long detach waits for the worker (restoring included). */
  static constexpr gint64 kDetachTimeoutUs = 500 * G_TIME_SPAN_MILLISECOND;

  SourceActuator ();
  ~SourceActuator ();
  SourceActuator (const SourceActuator &) = delete;
  SourceActuator & operator= (const SourceActuator &) = delete;

  /*
   * Binds @self's properties to @source, or to the nearest upstream element
   * of @self that has the exposure property when @source is NULL. On a
   * v4l2src an axis whose property it lacks is written as the V4L2 control
   * of that name in extra-controls (exposure: exposure_time_absolute, in
   * 100 µs). AE_GAIN_UNITS_AUTO becomes raw on v4l2src, raw on aravissrc
   * whose camera has only GainRaw, and dB otherwise. With
   * @restore_settings, detach writes back the exposure, gain and focus the
   * source had when it was prepared (its auto modes always are). FALSE with
   * a reason in *error when there is nothing to drive.
   */
  gboolean attach (GstElement * self, GstElement * source, const AeDriveNames & names,
      gboolean restore_settings, std::string * error);
  /* Stops the worker, puts back what it changed on the source, and removes
   * the bindings, within kDetachTimeoutUs whatever the camera does: a
   * worker still blocked in the camera then is abandoned with a warning on
   * the bus, and puts nothing back. */
  void detach ();

  /* TRUE when attached to a source that is no longer the nearest upstream
   * element of @self with the @exposure_name property (it was replaced). */
  gboolean source_replaced (GstElement * self, const std::string & exposure_name);
  /* TRUE when the source driven was in a bin and has been removed from it. */
  gboolean source_removed () const;

  GstElement *source () const;
  /* "exposure=ExposureTime gain=…": what is bound to what, for logs. */
  const std::string & description () const { return description_; }

  /* Latest value wins; never blocks on the camera. */
  void submit (const autoexposure::ExposureSettings & settings);

  /* Waits up to @timeout_us for the worker to have written every request
   * submitted so far; FALSE when it had not by then. For sources that are
   * not live: they would otherwise produce frames faster than the writes
   * land. */
  gboolean wait_written (gint64 timeout_us);

  /* TRUE on the worker thread while it writes settings. */
  static gboolean in_worker ();

  /* Waits up to @timeout_us for the worker to have prepared the source (auto
   * modes off, bounds read); FALSE when it had not by then. For sources that
   * are not live, whose first frames would otherwise pass unmetered in a
   * number that depends on the machine's load. */
  gboolean wait_prepared (gint64 timeout_us);

  /* TRUE once, when the worker has prepared the source; fills *state then. */
  gboolean take_prepared (AeSourceState * state);

  /* TRUE once after a write the source did not keep (it reads back another
   * value, or the camera refused it): the caller submits its request again
   * even if it has not changed. */
  gboolean take_unconfirmed ();

  struct Axis;  /* one driven property; public for the binding transform */
  struct Link;  /* one attachment, shared with its worker */

private:
  static gpointer worker_main (gpointer data);

  Link *link_ = nullptr;
  GThread *thread_ = nullptr;
  std::string description_;
};
