/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/mean_controller.h"

#include "autoexposure/decision_memory.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

namespace {

/* Means outside this range say little about the response slope. */
constexpr double kSlopeMeanMin = 0.02;
constexpr double kSlopeMeanMax = 0.9;
constexpr double kSlopeMin = 0.3;
constexpr double kSlopeMax = 1.5;

} /* namespace */

MeanController::MeanController()
{
	parameters_.add({"damping", 0.05, 1.0, 0.5,
			 "fraction of the log-error corrected per frame once converged"},
			&damping_);
	parameters_.add({"dead-band", 0.0, 0.5, 0.03,
			 "relative error around the target that counts as converged"},
			&dead_band_);
	parameters_.add({"max-step", 1.01, 64.0, 4.0,
			 "largest change of exposure value per frame, as a ratio"},
			&max_step_);
	parameters_.add_switch("fast-start", true,
			"on: no damping until the first convergence",
			&fast_start_);
	parameters_.add({"saturated-share", 0.0, 1.0, 0.5,
			 "share of clipped samples above which a bright frame steps down by max-step"},
			&saturated_share_);
}

void MeanController::configure(const ExposureLimits &limits, const ExposureSettings &start)
{
	(void)start;
	allocator_ = ExposureAllocator(limits);
	converged_once_ = false;
	reset_slope();
}

/*
 * The secant slope d ln(mean) / d ln(EV) between this frame and the last one
 * taken with a different exposure value: 1 for a linear sensor, ~0.45 for a
 * gamma-encoded one, smaller for log-like responses. Dividing the log error
 * by it turns one correction into (nearly) the whole way.
 */
double MeanController::response_slope(double ev_us, double mean)
{
	const bool usable = mean > kSlopeMeanMin && mean < kSlopeMeanMax;
	if (last_ev_us_ > 0.0 && usable) {
		const double d_ev = std::log(ev_us / last_ev_us_);
		if (std::fabs(d_ev) > 0.05) {
			const double beta = std::log(mean / last_mean_) / d_ev;
			if (std::isfinite(beta))
				slope_ = std::clamp(beta, kSlopeMin, kSlopeMax);
		}
	}
	if (usable) {
		last_ev_us_ = ev_us;
		last_mean_ = mean;
	}
	return slope_;
}

void MeanController::reset_slope()
{
	slope_ = 1.0;
	last_ev_us_ = 0.0;
	last_mean_ = 0.0;
}

ControllerOutput MeanController::process(const FrameContext &frame)
{
	return step(frame, frame.meter, 1.0);
}

ControllerOutput MeanController::step(const FrameContext &frame, const MeteringResult &m,
				      double boost)
{
	ControllerOutput out;
	out.metric = m.mean;
	if (m.weight <= 0.0)
		return out; /* nothing metered: leave the camera alone */

	const double ev_us = exposure_value_us(frame.taken_with);
	const double slope = response_slope(ev_us, m.mean);
	const double max_log_step = std::log(max_step_);

	double log_step;
	if (std::fabs(m.mean / target_ - 1.0) <= dead_band_) {
		converged_once_ = true;
		out.state = ControllerState::Converged;
		log_step = 0.0;
	} else {
		const double k = (fast_start_ && !converged_once_)
					 ? 1.0
					 : std::min(1.0, damping_ * boost);
		if (m.mean <= 1e-6)
			log_step = max_log_step;
		else
			log_step = k * std::log(target_ / m.mean) / slope;
		/* A clipped mean under-reads the light: step down by the full cap. */
		if (m.mean > target_ && m.saturated_fraction > saturated_share_)
			log_step = std::min(log_step, -max_log_step);
		log_step = std::clamp(log_step, -max_log_step, max_log_step);
		out.state = ControllerState::Searching;
	}

	/* Always answer with a request based on what this frame was taken
	 * with: frames still in flight under an older setting then repeat it
	 * instead of piling corrections on top of each other. */
	request_exposure_value(allocator_, frame.taken_with, ev_us * std::exp(log_step), &out);
	return out;
}

} /* namespace autoexposure */
