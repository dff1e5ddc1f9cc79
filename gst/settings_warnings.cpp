/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "settings_warnings.h"

static void
post_warning (GstElement * element, GQuark domain, gint code, const std::string & text)
{
  /* gst_element_message_full takes ownership of both strings. */
  gst_element_message_full (element, GST_MESSAGE_WARNING, domain, code,
      g_strdup (text.c_str ()), NULL, __FILE__, GST_FUNCTION, __LINE__);
}

void
SettingsWarnings::warn (GstElement * element, GQuark domain, gint code, const std::string & text)
{
  GstBus *bus = gst_element_get_bus (element);
  if (bus != NULL) {
    gst_object_unref (bus);
    post_warning (element, domain, code, text);
    return;
  }
  std::lock_guard<std::mutex> hold (lock_);
  pending_.push_back ({domain, code, text});
}

void
SettingsWarnings::warn_rejected (GstElement * element, GstDebugCategory * category,
    const char *property, const std::string & why)
{
  GST_CAT_WARNING_OBJECT (category, element, "%s rejected, old value kept: %s", property,
      why.c_str ());
  warn (element, GST_LIBRARY_ERROR, GST_LIBRARY_ERROR_SETTINGS,
      rejected_property_text (property, why));
}

void
SettingsWarnings::post_pending (GstElement * element)
{
  std::vector<Pending> pending;
  {
    std::lock_guard<std::mutex> hold (lock_);
    pending.swap (pending_);
  }
  for (const Pending &p : pending)
    post_warning (element, p.domain, p.code, p.text);
}

std::string
rejected_property_text (const char *property, const std::string & why)
{
  return std::string ("Invalid value for property '") + property + "': " + why +
      ". The previous value is kept.";
}
