/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/delay_estimator.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

namespace {

constexpr double kBlackMean = 0.01;     /* below: no shorter exposure can show */
constexpr double kClippedMean = 0.97;   /* above, or … */
constexpr double kClippedShare = 0.9;   /* … this share clipped: no longer one can */
constexpr double kFloorMean = 1e-3;     /* ln of a black frame's mean */
constexpr double kMinStepLogEv = 0.05;  /* smaller steps are lost in noise */
constexpr double kMinResponse = 0.015;  /* of the step: a frame mostly clipped still moves this much */
constexpr double kMinMove = 0.01;       /* ln mean: below, any change is noise */
constexpr double kMinShareMove = 0.005; /* of the clipped or black share: a change in them */
constexpr double kForget = 0.95;        /* about 20 frames */
constexpr double kMinCorrelation = 0.6;
constexpr double kMinMargin = 0.3;
constexpr double kMinExcitation = 0.1;  /* Σ (Δ ln EV)², forgotten: ~ one step of ×1.4 */
constexpr double kMinResponseEnergy = 0.01; /* Σ (Δ ln mean)²: ~ one change of 10 % */

} /* namespace */

FrameBrightness FrameBrightness::of(const MeteringResult &m)
{
	FrameBrightness b;
	if (m.weight <= 0.0 || !std::isfinite(m.mean))
		return b;
	b.metered = true;
	b.saturated = m.saturated_fraction;
	b.dark = m.dark_fraction;
	b.log_mean = std::log(std::max(m.mean, kFloorMean));
	b.black = m.mean < kBlackMean;
	b.clipped = m.mean > kClippedMean || m.saturated_fraction > kClippedShare;
	b.valid = !b.black && !b.clipped;
	return b;
}

StepResponse step_response(const FrameBrightness &before, const FrameBrightness &now,
			   double step_log_ev, double noise_log_mean)
{
	if (!before.metered || !now.metered)
		return StepResponse::Undecided;
	if (std::isnan(step_log_ev)) {
		const double moved = std::fabs(now.log_mean - before.log_mean);
		return moved >= std::max(3.0 * noise_log_mean, 3.0 * kMinMove)
			       ? StepResponse::Shows
			       : StepResponse::NotYet;
	}
	if (std::fabs(step_log_ev) < kMinStepLogEv || !std::isfinite(step_log_ev))
		return StepResponse::Undecided;
	const bool up = step_log_ev > 0.0;
	/* A black frame cannot get darker, a clipped one brighter; a step
	 * that leaves a clipped frame clipped (a black one black) may have
	 * landed unseen. */
	if ((!up && before.black) || (up && before.clipped))
		return StepResponse::Undecided;
	if ((!up && before.clipped && now.clipped && now.saturated >= before.saturated) ||
	    (up && before.black && now.black && now.dark >= before.dark))
		return StepResponse::Undecided;
	const double moved = (up ? 1.0 : -1.0) * (now.log_mean - before.log_mean);
	const double needed = step_needed(step_log_ev, noise_log_mean);
	if (moved >= needed)
		return StepResponse::Shows;
	/* Mostly clipped (or black), the mean hardly moves, the shares do. */
	const double sign = up ? 1.0 : -1.0;
	if (sign * (now.saturated - before.saturated) >= kMinShareMove ||
	    sign * (before.dark - now.dark) >= kMinShareMove)
		return StepResponse::Shows;
	/* Into black or clipping the change may be small in ln mean terms, but
	 * still there; from black any visible frame is the step. */
	if (up && before.black && !now.black)
		return StepResponse::Shows;
	if (!up && before.clipped && !now.clipped)
		return StepResponse::Shows;
	return StepResponse::NotYet;
}

double step_needed(double step_log_ev, double noise_log_mean)
{
	return std::max({3.0 * noise_log_mean, kMinResponse * std::fabs(step_log_ev), kMinMove});
}

void DelayEstimator::reset()
{
	*this = DelayEstimator();
}

double DelayEstimator::request_at(std::uint64_t frame) const
{
	return requests_[frame % kRing];
}

void DelayEstimator::record_request(std::uint64_t frame, double log_ev)
{
	/* Frames without a call keep the request before them. */
	if (have_request_)
		for (std::uint64_t k = last_request_frame_ + 1; k < frame && k <= last_request_frame_ + kRing;
		     k++)
			requests_[k % kRing] = requests_[last_request_frame_ % kRing];
	else
		requests_.fill(log_ev);
	requests_[frame % kRing] = log_ev;
	last_request_frame_ = frame;
	have_request_ = true;
}

void DelayEstimator::observe(std::uint64_t frame, const FrameBrightness &b)
{
	const bool pair = have_previous_ && previous_frame_ + 1 == frame && previous_.valid &&
			  b.valid && have_request_;
	if (pair) {
		const double dy = b.log_mean - previous_.log_mean;
		for (unsigned lag = 1; lag <= kMaxLag; lag++) {
			/* The request issued after frame n − lag is in effect at n. */
			if (frame < lag + 1 || frame - lag > last_request_frame_)
				continue;
			const double dx = request_at(frame - lag) - request_at(frame - lag - 1);
			sxy_[lag] = kForget * sxy_[lag] + dx * dy;
			sxx_[lag] = kForget * sxx_[lag] + dx * dx;
		}
		syy_ = kForget * syy_ + dy * dy;
	}
	previous_ = b;
	previous_frame_ = frame;
	have_previous_ = true;
}

double DelayEstimator::correlation(unsigned lag) const
{
	if (lag < 1 || lag > kMaxLag || sxx_[lag] <= 0.0 || syy_ < kMinResponseEnergy)
		return 0.0;
	return sxy_[lag] / std::sqrt(sxx_[lag] * syy_);
}

unsigned DelayEstimator::better_lag(unsigned in_use) const
{
	unsigned best = 0;
	double best_r = kMinCorrelation;
	for (unsigned lag = 1; lag <= kMaxLag; lag++) {
		const double r = correlation(lag);
		if (sxx_[lag] >= kMinExcitation && r >= best_r) {
			best = lag;
			best_r = r;
		}
	}
	if (best == 0 || best == in_use || best_r < correlation(in_use) + kMinMargin)
		return 0;
	return best;
}

} /* namespace autoexposure */
