/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "enum_type.h"

GType
ae_enum_type_once (GType * type, const gchar * name, const GEnumValue * values)
{
  if (g_once_init_enter (type)) {
    GType t = g_enum_register_static (name, values);
    g_once_init_leave (type, t);
  }
  return *type;
}
