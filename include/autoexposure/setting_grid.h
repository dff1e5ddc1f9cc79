/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/exposure_allocator.h"
#include "autoexposure/exposure_settings.h"

namespace autoexposure {

/**
 * The discrete settings the sweep and the particle filter search over
 * (Nguyen & Jeon: 15 exposure × 14 focus positions). Exposure level i of n
 * is the exposure value EV_min · (EV_max / EV_min)^(i / (n − 1)), log-spaced
 * over what the limits reach, split into shutter and gain by the
 * ExposureAllocator (gain only once the shutter is at its limit); focus
 * level j of m is focus_min + j (focus_max − focus_min) / (m − 1). An axis
 * whose limits are equal has one level. Levels may be fractional (the
 * filter's weighted mean): the same formulas in between.
 */
class SettingGrid
{
public:
	void configure(const ExposureLimits &limits, int exposure_levels, int focus_levels);

	int exposure_levels() const { return ne_; }
	int focus_levels() const { return nf_; }
	int size() const { return ne_ * nf_; }
	/** Cell index of levels (e, f); cells run exposure-fastest. */
	int cell(int e, int f) const { return f * ne_ + e; }
	int exposure_of(int cell) const { return cell % ne_; }
	int focus_of(int cell) const { return cell / ne_; }

	double exposure_value_us(double e_level) const;
	double focus(double f_level) const;
	ExposureSettings settings(double e_level, double f_level) const;
	ExposureSettings cell_settings(int cell) const
	{
		return settings(exposure_of(cell), focus_of(cell));
	}

	/** The (fractional) levels of @p s, clamped to the grid. */
	void levels_of(const ExposureSettings &s, double *e_level, double *f_level) const;

	/**
	 * The cell @p s was taken at: the nearest levels when both are within
	 * @p tolerance of a level step, else −1.
	 */
	int cell_of(const ExposureSettings &s, double tolerance = 0.25) const;

	const ExposureAllocator &allocator() const { return allocator_; }

private:
	ExposureAllocator allocator_{ExposureLimits{}};
	int ne_ = 1;
	int nf_ = 1;
	double log_ev_min_ = 0.0;
	double log_ev_step_ = 0.0; /**< 0 for one level */
	double focus_min_ = 0.0;
	double focus_step_ = 0.0;  /**< 0 for one level */
};

} /* namespace autoexposure */
