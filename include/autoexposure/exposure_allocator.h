/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/exposure_settings.h"

namespace autoexposure {

/**
 * Splits one exposure value (E · 10^(g/20), µs) into shutter and gain: the
 * shutter takes it up to its limit before any gain is added, so on the way
 * down gain goes first (Shim 2014 §V-A). With a flicker period the shutter
 * is a whole number of periods whenever it is longer than one period, and
 * gain makes up the remainder.
 */
class ExposureAllocator
{
public:
	explicit ExposureAllocator(const ExposureLimits &limits) : limits_(limits) {}

	ExposureSettings split(double exposure_value_us, double focus) const;

	/** The range of exposure values the limits can reach. */
	double min_exposure_value_us() const;
	double max_exposure_value_us() const;

	const ExposureLimits &limits() const { return limits_; }

private:
	ExposureLimits limits_;
};

} /* namespace autoexposure */
