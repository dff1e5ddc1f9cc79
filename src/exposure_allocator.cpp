/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/exposure_allocator.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

double ExposureAllocator::min_exposure_value_us() const
{
	return limits_.exposure_min_us * db_to_linear(limits_.gain_min_db);
}

double ExposureAllocator::max_exposure_value_us() const
{
	return limits_.exposure_max_us * db_to_linear(limits_.gain_max_db);
}

ExposureSettings ExposureAllocator::split(double exposure_value_us, double focus) const
{
	const double min_gain = db_to_linear(limits_.gain_min_db);
	const double ev = std::clamp(exposure_value_us, min_exposure_value_us(),
				     max_exposure_value_us());

	/* Shutter first: all of it at the lowest gain, up to the shutter limit. */
	double shutter_us = std::clamp(ev / min_gain, limits_.exposure_min_us,
				       limits_.exposure_max_us);

	/* Under mains light a shutter of whole periods sees the same light in
	 * every frame; the rest goes to gain. */
	const double period = limits_.flicker_period_us;
	if (period > 0.0 && shutter_us > period) {
		const double periods = std::floor(shutter_us / period + 1e-9);
		shutter_us = std::max(periods * period, limits_.exposure_min_us);
	}

	ExposureSettings s;
	s.exposure_us = shutter_us;
	s.gain_db = std::clamp(linear_to_db(ev / shutter_us), limits_.gain_min_db,
			       limits_.gain_max_db);
	s.focus = std::clamp(focus, limits_.focus_min, limits_.focus_max);
	return s;
}

} /* namespace autoexposure */
