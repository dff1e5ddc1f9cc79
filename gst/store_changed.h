/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <glib.h>

/*
 * Stores @value in *@field; TRUE when that changed it, so set_property
 * notifies only on a change. The caller holds what guards *@field.
 */
template < typename T > static inline gboolean
store_changed (T * field, const T & value)
{
  const gboolean changed = *field != value;
  *field = value;
  return changed;
}
