/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>

#include <string>

#include "autoexposure/parameters.h"

/*
 * The numeric fields of the `parameters` property's structure as a core
 * parameter list. Strings that hold one number and booleans (0/1) count
 * as numbers; any other type gives FALSE with the reason in *error. Kept
 * apart from the element so the fuzz target can call it without one.
 */
gboolean ae_structure_to_parameters (const GstStructure * s,
    autoexposure::ParameterList * out, std::string * error);
