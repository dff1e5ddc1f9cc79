/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "settings_warnings.h"

#include <cstdio>

#include "autoexposure/text_excerpt.h"

std::string
ae_printable_text (const std::string & text)
{
  std::string out;
  const gchar *p = text.data ();
  const gchar *const end = p + text.size ();
  while (p < end) {
    const gchar *bad = NULL;
    if (g_utf8_validate_len (p, end - p, &bad)) {
      out.append (p, end);
      break;
    }
    out.append (p, bad);
    char hex[8];
    std::snprintf (hex, sizeof (hex), "\\x%02X", (unsigned) (guchar) * bad);
    out += hex;
    p = bad + 1;
  }
  return out;
}

std::string
ae_quoted_input (const char *text)
{
  return ae_printable_text (autoexposure::text_excerpt (text ? text : ""));
}

static void
post_warning (GstElement * element, GQuark domain, gint code, const std::string & text)
{
  /* gst_element_message_full takes ownership of both strings. Every
   * warning may quote a user's bytes: made valid UTF-8 here, once. */
  gst_element_message_full (element, GST_MESSAGE_WARNING, domain, code,
      g_strdup (ae_printable_text (text).c_str ()), NULL, __FILE__, GST_FUNCTION, __LINE__);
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
      ae_printable_text (why).c_str ());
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
