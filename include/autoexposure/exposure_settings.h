/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

namespace autoexposure {

/** What a frame is taken with, or what a controller asks the camera for. */
struct ExposureSettings {
	double exposure_us = 10000.0; /**< shutter time, microseconds */
	double gain_db = 0.0;         /**< analogue gain, dB */
	double focus = 0.0;           /**< focus position, source units */

	bool operator==(const ExposureSettings &o) const
	{
		return exposure_us == o.exposure_us && gain_db == o.gain_db &&
		       focus == o.focus;
	}
	bool operator!=(const ExposureSettings &o) const { return !(*this == o); }
};

double db_to_linear(double gain_db);
double linear_to_db(double factor);

/** The linear brightness factor of a setting: E · 10^(g/20), in µs. */
double exposure_value_us(const ExposureSettings &s);

/** User and camera bounds; the controller never requests outside them. */
struct ExposureLimits {
	double exposure_min_us = 10.0;
	double exposure_max_us = 1.0e6;
	double gain_min_db = 0.0;
	double gain_max_db = 24.0;
	double focus_min = 0.0;
	double focus_max = 1.0;
	/** Mains flicker period; 0 disables quantisation of the shutter. */
	double flicker_period_us = 0.0;

	/** False (and a reason in *error) when a pair is inverted or not finite. */
	bool valid(std::string *error = nullptr) const;
	/** The tighter of both bounds on every axis. */
	ExposureLimits intersect(const ExposureLimits &o) const;
	ExposureSettings clamp(const ExposureSettings &s) const;

	bool operator==(const ExposureLimits &o) const
	{
		return exposure_min_us == o.exposure_min_us && exposure_max_us == o.exposure_max_us &&
		       gain_min_db == o.gain_min_db && gain_max_db == o.gain_max_db &&
		       focus_min == o.focus_min && focus_max == o.focus_max &&
		       flicker_period_us == o.flicker_period_us;
	}
	bool operator!=(const ExposureLimits &o) const { return !(*this == o); }
};

} /* namespace autoexposure */
