/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "rig_membership.h"

GST_DEBUG_CATEGORY_EXTERN (gst_autoexposure_debug);
#define GST_CAT_DEFAULT gst_autoexposure_debug

namespace ae = autoexposure;

RigMembership::~RigMembership ()
{
  leave ("the element is gone");
}

void
RigMembership::set_group (const char *group)
{
  std::lock_guard < std::mutex > lock (mutex_);
  group_ = group ? group : "";
}

std::string
RigMembership::group () const
{
  std::lock_guard < std::mutex > lock (mutex_);
  return group_;
}

void
RigMembership::set_offset_ev (double offset_ev)
{
  std::lock_guard < std::mutex > lock (mutex_);
  offset_ev_ = offset_ev;
}

double
RigMembership::offset_ev () const
{
  std::lock_guard < std::mutex > lock (mutex_);
  return offset_ev_;
}

bool
RigMembership::grouped () const
{
  return !group ().empty ();
}

void
RigMembership::keep_controller (std::unique_ptr < ae::Controller > controller,
    double target, double probe_budget)
{
  if (controller) {
    /* The rig lets go of the old one before it is destroyed. */
    if (rig_)
      rig_->set_controller (id_, controller.get ());
    controller_ = std::move (controller);
  }
  if (controller_) {
    controller_->set_target (target);
    controller_->set_probe_budget (probe_budget);
  }
}

void
RigMembership::join (GstElement * element, const std::string & group, double offset_ev)
{
  rig_ = ae::RigRegistry::instance ().rig (group);
  id_ = rig_->join (offset_ev, controller_.get ());
  joined_group_ = group;
  joined_offset_ev_ = offset_ev;
  GST_INFO_OBJECT (element, "joined rig \"%s\" (%u cameras)", group.c_str (),
      rig_->joined ());
}

void
RigMembership::start (GstElement * element)
{
  const std::string group = this->group ();
  if (!rig_ && !group.empty ())
    join (element, group, offset_ev ());
}

std::unique_ptr < ae::Controller > RigMembership::release_controller ()
{
  leave ("its group was cleared");
  return std::move (controller_);
}

void
RigMembership::step (GstElement * element, const ae::RigFrame & frame,
    ae::ControllerOutput * out)
{
  const std::string group = this->group ();
  const double offset_ev = this->offset_ev ();
  if (rig_ && group != joined_group_)
    leave ("its group changed");
  if (group.empty ())
    return;
  if (!rig_) {
    join (element, group, offset_ev);
  } else if (offset_ev != joined_offset_ev_) {
    rig_->set_offset (id_, offset_ev);
    joined_offset_ev_ = offset_ev;
  }

  last_ = rig_->submit (id_, frame);
  GST_LOG_OBJECT (element, "frame %" G_GUINT64_FORMAT ": decision %" G_GUINT64_FORMAT
      " (%.1f us, %.2f dB), %u of %u cameras", frame.frame, (guint64) last_.id,
      last_.request.exposure_us, last_.request.gain_db, last_.present, last_.members);
  if (!last_.warning.empty ())
    GST_ELEMENT_WARNING (element, LIBRARY, SETTINGS, ("%s", last_.warning.c_str ()), (NULL));
  *out = last_.output;
  out->has_request = frame.ready && last_.id > 0;
  out->request = last_.request;
}

void
RigMembership::leave (const char *why)
{
  if (!rig_)
    return;
  rig_->leave (id_, why);
  rig_.reset ();
  joined_group_.clear ();
  last_ = ae::RigDecision ();
}

void
RigMembership::annotate (GstStructure * s) const
{
  if (!rig_)
    return;
  gst_structure_set (s,
      "group", G_TYPE_STRING, joined_group_.c_str (),
      "members", G_TYPE_UINT, last_.members,
      "exposure-offset", G_TYPE_DOUBLE, joined_offset_ev_,
      "rig-decision", G_TYPE_UINT64, (guint64) last_.id,
      "rig-exposure", G_TYPE_DOUBLE, last_.settings.exposure_us,
      "rig-gain", G_TYPE_DOUBLE, last_.settings.gain_db,
      "rig-focus", G_TYPE_DOUBLE, last_.settings.focus,
      "rig-metric", G_TYPE_DOUBLE, last_.output.metric,
      "rig-state", G_TYPE_STRING, ae::controller_state_name (last_.output.state),
      "rig-present", G_TYPE_UINT, last_.present,
      "rig-partial", G_TYPE_BOOLEAN, (gboolean) last_.partial,
      "rig-limits-empty", G_TYPE_BOOLEAN, (gboolean) last_.limits_empty,
      "rig-instants", G_TYPE_UINT64, (guint64) last_.instants,
      "rig-partial-instants", G_TYPE_UINT64, (guint64) last_.partial_instants,
      "rig-late-frames", G_TYPE_UINT64, (guint64) last_.late_frames,
      "rig-mismatched-instants", G_TYPE_UINT64, (guint64) last_.mismatched_instants, NULL);
}
