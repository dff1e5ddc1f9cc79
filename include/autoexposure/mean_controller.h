/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/controller.h"
#include "autoexposure/exposure_allocator.h"

namespace autoexposure {

/**
 * Mean brightness towards a target, the "built-in AE" baseline (ALGORITHMS.md
 * §1): EV_{t+1} = EV_t · (target/mean)^(k/β), where β is the measured
 * slope d ln(mean)/d ln(EV) of the camera's response (1 for a linear
 * sensor), k the damping (1 during the fast start), a dead-band around the
 * target and a cap on the change per frame. Clipped frames step by the cap.
 */
class MeanController : public Controller
{
public:
	MeanController();

	const char *name() const override { return "mean"; }
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;
	void set_target(double target) override { target_ = target; }

	double target() const { return target_; }

protected:
	/**
	 * One step towards the target from metering @p m (whatever region the
	 * caller weighted), the log error scaled by @p boost (the correction
	 * per frame is capped at the whole way: k·boost ≤ 1).
	 */
	ControllerOutput step(const FrameContext &frame, const MeteringResult &m, double boost);
	/** Forget the measured response slope (the metered region changed). */
	void reset_slope();

private:
	double response_slope(double ev_us, double mean);

	ExposureAllocator allocator_{ExposureLimits{}};
	double target_ = 0.4;

	/* Tunables (see the parameter table for meaning and range). */
	double damping_ = 0.5;
	double dead_band_ = 0.03;
	double max_step_ = 4.0;
	bool fast_start_ = true;
	double saturated_share_ = 0.5;

	bool converged_once_ = false;
	double slope_ = 1.0;
	double last_ev_us_ = 0.0;
	double last_mean_ = 0.0;
};

} /* namespace autoexposure */
