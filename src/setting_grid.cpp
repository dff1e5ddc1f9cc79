/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/setting_grid.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

void SettingGrid::configure(const ExposureLimits &limits, int exposure_levels, int focus_levels)
{
	allocator_ = ExposureAllocator(limits);
	const double lo = std::log(allocator_.min_exposure_value_us());
	const double hi = std::log(allocator_.max_exposure_value_us());
	/* Equal limits (within rounding) leave one level, not n copies of it. */
	ne_ = hi - lo > 1e-9 ? std::max(1, exposure_levels) : 1;
	log_ev_min_ = lo;
	log_ev_step_ = ne_ > 1 ? (hi - lo) / (ne_ - 1) : 0.0;
	const double span = limits.focus_max - limits.focus_min;
	nf_ = span > 0.0 ? std::max(1, focus_levels) : 1;
	focus_min_ = limits.focus_min;
	focus_step_ = nf_ > 1 ? span / (nf_ - 1) : 0.0;
}

double SettingGrid::exposure_value_us(double e_level) const
{
	return std::exp(log_ev_min_ + std::clamp(e_level, 0.0, ne_ - 1.0) * log_ev_step_);
}

double SettingGrid::focus(double f_level) const
{
	return focus_min_ + std::clamp(f_level, 0.0, nf_ - 1.0) * focus_step_;
}

ExposureSettings SettingGrid::settings(double e_level, double f_level) const
{
	return allocator_.split(exposure_value_us(e_level), focus(f_level));
}

void SettingGrid::levels_of(const ExposureSettings &s, double *e_level, double *f_level) const
{
	const double ev = autoexposure::exposure_value_us(s);
	double e = 0.0, f = 0.0;
	if (log_ev_step_ > 0.0 && ev > 0.0)
		e = std::clamp((std::log(ev) - log_ev_min_) / log_ev_step_, 0.0, ne_ - 1.0);
	if (focus_step_ > 0.0 && std::isfinite(s.focus))
		f = std::clamp((s.focus - focus_min_) / focus_step_, 0.0, nf_ - 1.0);
	if (e_level)
		*e_level = e;
	if (f_level)
		*f_level = f;
}

int SettingGrid::cell_of(const ExposureSettings &s, double tolerance) const
{
	const double ev = autoexposure::exposure_value_us(s);
	if (!(ev > 0.0) || !std::isfinite(s.focus))
		return -1;
	int e = 0, f = 0;
	if (log_ev_step_ > 0.0) {
		const double x = (std::log(ev) - log_ev_min_) / log_ev_step_;
		e = static_cast<int>(std::lround(x));
		if (e < 0 || e >= ne_ || std::fabs(x - e) > tolerance)
			return -1;
	}
	if (focus_step_ > 0.0) {
		const double y = (s.focus - focus_min_) / focus_step_;
		f = static_cast<int>(std::lround(y));
		if (f < 0 || f >= nf_ || std::fabs(y - f) > tolerance)
			return -1;
	}
	return cell(e, f);
}

} /* namespace autoexposure */
