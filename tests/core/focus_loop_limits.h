/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/defocus_blur.h"

/* The limits of the focus-driving closed-loop tests: shutter 20 µs to one
 * 30 fps frame period, gain to 12 dB, hdrsimsrc's focus range 0..1.3 (14
 * levels 0.1 D apart, 0.5 the room's sharp focus among them). */
inline autoexposure::ExposureLimits focus_loop_limits()
{
	autoexposure::ExposureLimits l;
	l.exposure_min_us = 20.0;
	l.exposure_max_us = 33000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 12.0;
	l.focus_min = 0.0;
	l.focus_max = autoexposure::sim::kFocusMax;
	return l;
}
