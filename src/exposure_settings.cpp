/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/exposure_settings.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

double db_to_linear(double gain_db)
{
	return std::pow(10.0, gain_db / 20.0);
}

double linear_to_db(double factor)
{
	return 20.0 * std::log10(factor);
}

double exposure_value_us(const ExposureSettings &s)
{
	return s.exposure_us * db_to_linear(s.gain_db);
}

namespace {

bool check_pair(const char *name, double lo, double hi, std::string *error)
{
	if (!std::isfinite(lo) || !std::isfinite(hi)) {
		if (error)
			*error = std::string(name) + " limits must be finite numbers";
		return false;
	}
	if (lo > hi) {
		if (error)
			*error = std::string(name) + " minimum (" + std::to_string(lo) +
				 ") is above its maximum (" + std::to_string(hi) + ")";
		return false;
	}
	return true;
}

} /* namespace */

bool ExposureLimits::valid(std::string *error) const
{
	if (!check_pair("exposure", exposure_min_us, exposure_max_us, error) ||
	    !check_pair("gain", gain_min_db, gain_max_db, error) ||
	    !check_pair("focus", focus_min, focus_max, error))
		return false;
	if (exposure_min_us <= 0.0) {
		if (error)
			*error = "exposure minimum must be above 0 µs";
		return false;
	}
	if (!std::isfinite(flicker_period_us) || flicker_period_us < 0.0) {
		if (error)
			*error = "flicker period must be 0 (off) or a positive time";
		return false;
	}
	return true;
}

ExposureLimits ExposureLimits::intersect(const ExposureLimits &o) const
{
	ExposureLimits r = *this;
	r.exposure_min_us = std::max(exposure_min_us, o.exposure_min_us);
	r.exposure_max_us = std::min(exposure_max_us, o.exposure_max_us);
	r.gain_min_db = std::max(gain_min_db, o.gain_min_db);
	r.gain_max_db = std::min(gain_max_db, o.gain_max_db);
	r.focus_min = std::max(focus_min, o.focus_min);
	r.focus_max = std::min(focus_max, o.focus_max);
	r.flicker_period_us = std::max(flicker_period_us, o.flicker_period_us);
	return r;
}

ExposureSettings ExposureLimits::clamp(const ExposureSettings &s) const
{
	ExposureSettings r;
	r.exposure_us = std::clamp(s.exposure_us, exposure_min_us, exposure_max_us);
	r.gain_db = std::clamp(s.gain_db, gain_min_db, gain_max_db);
	r.focus = std::clamp(s.focus, focus_min, focus_max);
	return r;
}

} /* namespace autoexposure */
