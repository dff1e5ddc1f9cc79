/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/exposure_settings.h"

/* Settings of the exposure-only tests: shutter @p us, no gain, the room's
 * sharp focus. */
inline autoexposure::ExposureSettings shutter(double us)
{
	autoexposure::ExposureSettings s;
	s.exposure_us = us;
	s.gain_db = 0.0;
	s.focus = 0.5;
	return s;
}

/* Shutter from @p min_us to @p max_us, no gain. */
inline autoexposure::ExposureLimits shutter_limits(double min_us, double max_us)
{
	autoexposure::ExposureLimits l;
	l.exposure_min_us = min_us;
	l.exposure_max_us = max_us;
	l.gain_min_db = 0.0;
	l.gain_max_db = 0.0;
	return l;
}
