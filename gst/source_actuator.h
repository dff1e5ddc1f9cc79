/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

#include <gst/gst.h>

#include "autoexposure/exposure_settings.h"

/* Which source property each axis drives; empty = do not drive. */
struct AeDriveNames {
  std::string exposure;
  std::string gain;
  std::string focus;
};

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
};

/*
 * Drives a camera source: finds it, binds the autoexposure element's own
 * `exposure`, `gain` and `focus` properties to the source's properties
 * (with unit transforms), turns the source's own auto-exposure off, reads
 * its real bounds, and writes new settings on a worker thread: camera
 * sources such as aravissrc hold their object lock while waiting for a
 * frame, so a write can block for a frame period or longer. The streaming
 * thread only ever posts the latest request.
 */
class SourceActuator
{
public:
  SourceActuator ();
  ~SourceActuator ();
  SourceActuator (const SourceActuator &) = delete;
  SourceActuator & operator= (const SourceActuator &) = delete;

  /*
   * Binds @self's properties to @source, or to the nearest upstream element
   * of @self that has the exposure property when @source is NULL. FALSE with
   * a reason in *error when there is nothing to drive.
   */
  gboolean attach (GstElement * self, GstElement * source, const AeDriveNames & names,
      std::string * error);
  /* Stops the worker and removes the bindings. */
  void detach ();

  /* TRUE when attached to a source that is no longer the nearest upstream
   * element of @self with the @exposure_name property (it was replaced). */
  gboolean source_replaced (GstElement * self, const std::string & exposure_name);

  GstElement *source () const { return source_; }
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

  /* TRUE once, when the worker has prepared the source; fills *state then. */
  gboolean take_prepared (AeSourceState * state);

  /* TRUE once after a write the source did not keep (it reads back another
   * value, or the camera refused it): the caller submits its request again
   * even if it has not changed. */
  gboolean take_unconfirmed ();

  struct Axis;  /* one driven property; public for the binding transform */

private:
  static gpointer worker_main (gpointer data);
  void prepare ();
  void write (const autoexposure::ExposureSettings & s);
  gboolean confirm (const autoexposure::ExposureSettings & s);

  GstElement *self_ = nullptr;
  GstElement *source_ = nullptr;
  std::string description_;
  Axis *axes_ = nullptr;        /* exposure, gain, focus */
  gboolean is_aravis_ = FALSE;
  gboolean is_v4l2_ = FALSE;

  GThread *thread_ = nullptr;
  GMutex lock_;
  GCond cond_;
  GCond written_cond_;          /* signalled when a write has been made */
  gboolean writing_ = FALSE;
  gboolean quit_ = FALSE;
  gboolean has_pending_ = FALSE;
  autoexposure::ExposureSettings pending_;
  gboolean prepared_ = FALSE;
  gboolean prepared_taken_ = FALSE;
  gboolean unconfirmed_ = FALSE;
  gboolean warned_unconfirmed_ = FALSE;
  AeSourceState state_;
};
