/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>

#include <mutex>
#include <string>
#include <vector>

/*
 * Warnings about rejected property values. gst-launch (and
 * gst_parse_launch) sets properties before the element has a bus, where a
 * posted warning is lost: such warnings are kept and posted when the
 * element starts, so the user sees every rejected value. Thread-safe.
 */
class SettingsWarnings
{
public:
  /* Posts @text as a GST_MESSAGE_WARNING of @domain / @code now when
   * @element has a bus, else keeps it for post_pending(). */
  void warn (GstElement * element, GQuark domain, gint code, const std::string & text);
  /* warn() of rejected_property_text() as a GST_LIBRARY_ERROR_SETTINGS, also
   * logged in @category: how the elements refuse a property value. */
  void warn_rejected (GstElement * element, GstDebugCategory * category,
      const char *property, const std::string & why);
  /* Posts the kept warnings, in the order they came. */
  void post_pending (GstElement * element);

private:
  struct Pending
  {
    GQuark domain;
    gint code;
    std::string text;
  };
  std::mutex lock_;
  std::vector<Pending> pending_;
};

/* @text with each byte that is not valid UTF-8 (and NUL) as \xNN: GError
 * messages must be UTF-8 (Python's parse_warning raises on anything else). */
std::string ae_printable_text (const std::string & text);

/* How a message quotes a user's string: printable, and at most
 * autoexposure::kExcerptBytes of it, with an ellipsis when longer. */
std::string ae_quoted_input (const char *text);

/* "Invalid value for property 'NAME': WHY. The previous value is kept." */
std::string rejected_property_text (const char *property, const std::string & why);
