/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "parameter_structure.h"

gboolean
ae_structure_to_parameters (const GstStructure * s, autoexposure::ParameterList * out,
    std::string * error)
{
  out->clear ();
  const int n = gst_structure_n_fields (s);
  for (int i = 0; i < n; i++) {
    const gchar *name = gst_structure_nth_field_name (s, i);
    const GValue *v = gst_structure_get_value (s, name);
    GValue d = G_VALUE_INIT;
    g_value_init (&d, G_TYPE_DOUBLE);
    gboolean ok = FALSE;
    if (G_VALUE_HOLDS_STRING (v)) {
      const gchar *str = g_value_get_string (v);
      gchar *end = NULL;
      double x = str ? g_ascii_strtod (str, &end) : 0.0;
      ok = str && end != str && *end == '\0';
      if (ok)
        g_value_set_double (&d, x);
      /* A switch typed as a string, refine=(string)false. */
      if (!ok && str && (g_ascii_strcasecmp (str, "true") == 0
              || g_ascii_strcasecmp (str, "false") == 0)) {
        g_value_set_double (&d, g_ascii_strcasecmp (str, "true") == 0 ? 1.0 : 0.0);
        ok = TRUE;
      }
    } else if (G_VALUE_HOLDS_BOOLEAN (v)) {
      g_value_set_double (&d, g_value_get_boolean (v) ? 1.0 : 0.0);
      ok = TRUE;
    } else if (g_value_type_transformable (G_VALUE_TYPE (v), G_TYPE_DOUBLE)
        && (G_VALUE_HOLDS_INT (v) || G_VALUE_HOLDS_UINT (v) || G_VALUE_HOLDS_DOUBLE (v)
            || G_VALUE_HOLDS_FLOAT (v) || G_VALUE_HOLDS_INT64 (v)
            || G_VALUE_HOLDS_UINT64 (v))) {
      ok = g_value_transform (v, &d);
    }
    if (!ok) {
      *error = std::string ("parameter \"") + name + "\" is not a number nor a boolean";
      g_value_unset (&d);
      return FALSE;
    }
    out->emplace_back (name, g_value_get_double (&d));
    g_value_unset (&d);
  }
  return TRUE;
}
