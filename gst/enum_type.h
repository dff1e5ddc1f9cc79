/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <glib-object.h>

/*
 * The GType of the enum @name, registered from @values on the first call
 * (thread-safe) and kept in *@type, the caller's static GType (0 at
 * first). @values: the caller's static table, ending in {0, NULL, NULL}.
 */
GType ae_enum_type_once (GType * type, const gchar * name, const GEnumValue * values);
