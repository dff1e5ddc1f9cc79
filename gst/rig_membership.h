/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include <gst/gst.h>

#include "autoexposure/rig.h"

/*
 * An autoexposure element's part in a rig (the `group` and
 * `exposure-offset` properties): joins the process's rig of its group,
 * hands it each frame and the element's controller, and turns the rig's
 * decision into the element's request and message fields. With an empty
 * group it does nothing and the element runs alone, as before.
 */
class RigMembership
{
public:
  ~RigMembership ();

  /* Properties, any thread. */
  void set_group (const char *group);
  std::string group () const;
  void set_offset_ev (double offset_ev);
  double offset_ev () const;

  /* Streaming thread. */

  /* Joins the rig of the group, if any, before the first frame: every
   * element of a pipeline starts before frames flow, so no camera's first
   * instant is decided before the others joined. */
  void start (GstElement * element);
  /* TRUE when the element is to be in a rig (its group is not empty). */
  bool grouped () const;
  /* Takes the element's new controller (if any) for the rig, and the
   * target and probe budget it is to work with. */
  void keep_controller (std::unique_ptr<autoexposure::Controller> controller,
      double target, double probe_budget);
  bool holds_controller () const { return controller_ != nullptr; }
  /* Leaves the rig and gives the controller back to the element. */
  std::unique_ptr<autoexposure::Controller> release_controller ();
  /* Joins when needed, hands @frame to the rig and puts its answer in
   * *out (a request whenever the rig has decided); warns through @element. */
  void step (GstElement * element, const autoexposure::RigFrame & frame,
      autoexposure::ControllerOutput * out);
  /* Leaves the rig (it goes on without this camera); the next step() joins again. */
  void leave (const char *why);
  /* The rig's fields of the `autoexposure` message, when in one. */
  void annotate (GstStructure * s) const;

private:
  void join (GstElement * element, const std::string & group, double offset_ev);

  mutable std::mutex mutex_;    /* guards group_ and offset_ev_ */
  std::string group_;
  double offset_ev_ = 0.0;

  std::string joined_group_;
  double joined_offset_ev_ = 0.0;
  std::shared_ptr<autoexposure::Rig> rig_;
  autoexposure::Rig::MemberId id_ = 0;
  std::unique_ptr<autoexposure::Controller> controller_;
  autoexposure::RigDecision last_;
};
