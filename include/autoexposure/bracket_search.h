/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cmath>

namespace autoexposure {

/**
 * The start-up search the gradient controllers run before their papers'
 * small updates take over: every frame's direction (too dark / too bright)
 * tightens a bracket of exposure values around the set point; steps grow
 * while the direction stays, never jump past the other end of the bracket
 * (they halve it instead), and the search ends when the bracket is narrow
 * or a direction contradicts it (the set point is here, or the scene moved).
 */
class BracketSearch
{
public:
	/** Starts a search when @p enabled, else leaves it off. */
	void start(bool enabled);
	void stop() { active_ = false; }
	bool active() const { return active_; }

	/**
	 * The log step to take from @p ev_us, given the controller's own
	 * @p log_step in @p direction (±1): at least @p min_log_step, grown
	 * while the direction stays, within ±@p max_log_step and the bracket.
	 * With a @p strength (how far off the controller sees the frame, e.g.
	 * |∂ln M/∂ln EV|; 0: none) at both ends of the bracket, the step goes
	 * to the point between them where the strength interpolates linearly in
	 * ln EV to 0 (regula falsi), kept 15 % of the bracket inside its ends,
	 * instead of growing or halving.
	 * Returns @p log_step unchanged once the search has ended.
	 */
	double step(double ev_us, double direction, double log_step, double max_log_step,
		    double min_log_step = 0.0, double strength = 0.0);

private:
	bool active_ = false;
	double too_dark_ev_us_ = 0.0;
	double too_bright_ev_us_ = HUGE_VAL;
	/* The strengths seen at the two ends (0: none given). */
	double too_dark_strength_ = 0.0;
	double too_bright_strength_ = 0.0;
	double last_log_step_ = 0.0;
};

} /* namespace autoexposure */
