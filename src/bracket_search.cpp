/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/bracket_search.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

namespace {

/* A bracket narrower than this ratio hands over to the controller's update. */
constexpr double kNarrowBracket = 1.25;
/* Growth of the step while the direction stays. */
constexpr double kSearchGrowth = 2.0;
/* The interpolated point stays this share of the bracket inside its ends, so
 * that a skewed secant still shrinks the bracket. */
constexpr double kInsideShare = 0.15;

} /* namespace */

void BracketSearch::start(bool enabled)
{
	active_ = enabled;
	too_dark_ev_us_ = 0.0;
	too_bright_ev_us_ = HUGE_VAL;
	too_dark_strength_ = too_bright_strength_ = 0.0;
	last_log_step_ = 0.0;
}

double BracketSearch::step(double ev_us, double direction, double log_step, double max_log_step,
			   double min_log_step, double strength)
{
	if (direction > 0.0) {
		if (ev_us >= too_bright_ev_us_) {
			active_ = false;
		} else if (ev_us >= too_dark_ev_us_) {
			too_dark_ev_us_ = ev_us;
			too_dark_strength_ = std::fabs(strength);
		}
	} else {
		if (ev_us <= too_dark_ev_us_) {
			active_ = false;
		} else if (ev_us <= too_bright_ev_us_) {
			too_bright_ev_us_ = ev_us;
			too_bright_strength_ = std::fabs(strength);
		}
	}
	if (!active_)
		return log_step;
	if (too_bright_ev_us_ / too_dark_ev_us_ < kNarrowBracket)
		active_ = false;
	/* Still going the same way as the last step: the estimate falls
	 * short, so widen the step. */
	log_step = direction * std::max(std::fabs(log_step), min_log_step);
	if (last_log_step_ * direction > 0.0)
		log_step = direction * std::max(std::fabs(log_step),
						kSearchGrowth * std::fabs(last_log_step_));
	log_step = std::clamp(log_step, -max_log_step, max_log_step);
	/* Both ends with a strength: the secant's zero between them (regula
	 * falsi), kept inside the bracket. */
	const double sum = too_dark_strength_ + too_bright_strength_;
	if (too_dark_ev_us_ > 0.0 && std::isfinite(too_bright_ev_us_) && sum > 0.0 &&
	    too_dark_strength_ > 0.0 && too_bright_strength_ > 0.0) {
		const double share = std::clamp(too_dark_strength_ / sum, kInsideShare,
						1.0 - kInsideShare);
		const double lo = std::log(too_dark_ev_us_), hi = std::log(too_bright_ev_us_);
		log_step = lo + share * (hi - lo) - std::log(ev_us);
		last_log_step_ = log_step;
		return log_step;
	}
	/* Never step past the other end of the bracket: halve it instead. */
	const double wanted_us = ev_us * std::exp(log_step);
	if (direction > 0.0 && wanted_us >= too_bright_ev_us_)
		log_step = 0.5 * std::log(too_bright_ev_us_ / ev_us);
	else if (direction < 0.0 && wanted_us <= too_dark_ev_us_)
		log_step = 0.5 * std::log(too_dark_ev_us_ / ev_us);
	last_log_step_ = log_step;
	return log_step;
}

} /* namespace autoexposure */
