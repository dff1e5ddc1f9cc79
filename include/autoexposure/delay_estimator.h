/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <array>
#include <cstdint>

#include "autoexposure/metering.h"

namespace autoexposure {

/**
 * The log brightness of a metered frame, or no value when the frame says
 * nothing about its exposure (black, or clipped so far that a change of
 * exposure cannot show). What the delay is measured on.
 */
struct FrameBrightness {
	bool metered = false; /**< the frame was metered at all */
	bool valid = false;   /**< metered, neither black nor clipped */
	double log_mean = 0.0; /**< ln of the metered mean, floored at 1e-3 (black) */
	bool black = false;    /**< too dark for a shorter exposure to show */
	bool clipped = false;  /**< too bright for a longer exposure to show */
	double saturated = 0.0; /**< share of clipped samples: it moves where the mean hardly does */
	double dark = 0.0;      /**< share of black samples */

	static FrameBrightness of(const MeteringResult &m);
};

/**
 * Whether the brightness of frame @p now, against @p before (a frame taken
 * with the previous setting), shows a change of exposure value of
 * @p step_log_ev (ln of the ratio; NaN: a change of unknown size and
 * direction). Undecided when the step cannot show: too small, darker from a
 * black frame, brighter from a clipped one, either frame not metered.
 */
enum class StepResponse { Shows, NotYet, Undecided };
StepResponse step_response(const FrameBrightness &before, const FrameBrightness &now,
			   double step_log_ev, double noise_log_mean);
/** The change of ln mean a step of @p step_log_ev must make to show (step_response()). */
double step_needed(double step_log_ev, double noise_log_mean);

/**
 * Checks, while the loop pairs frames by a control delay, whether another
 * delay fits the frames better: for every lag 1..kMaxLag the correlation of
 * each frame's change of log brightness with the change of the requested
 * log exposure value that lag implies, exponentially forgotten over about
 * 20 frames. A lag with clearly more correlation than the one in use, on
 * enough change of exposure, means the delay in use is wrong.
 */
class DelayEstimator
{
public:
	static constexpr unsigned kMaxLag = 8;

	void reset();
	/** The request in force after frame @p frame (ln exposure value); call once per frame, after observe(). */
	void record_request(std::uint64_t frame, double log_ev);
	/** Frame @p frame's brightness (frames count up by one). */
	void observe(std::uint64_t frame, const FrameBrightness &b);
	/**
	 * A lag (1..kMaxLag) that fits clearly better than @p in_use, or 0: its
	 * correlation ≥ 0.6 and ≥ 0.3 above @p in_use's, with enough change of
	 * exposure under that lag to tell.
	 */
	unsigned better_lag(unsigned in_use) const;
	/** The correlation of lag @p lag so far (0 without data, or while the brightness has hardly changed). */
	double correlation(unsigned lag) const;

private:
	static constexpr unsigned kRing = kMaxLag + 2;
	double request_at(std::uint64_t frame) const;

	std::array<double, kRing> requests_{}; /* ln EV in force after frame k, at k % kRing */
	std::uint64_t last_request_frame_ = 0;
	bool have_request_ = false;
	std::array<double, kMaxLag + 1> sxy_{};
	std::array<double, kMaxLag + 1> sxx_{};
	double syy_ = 0.0;
	FrameBrightness previous_;
	std::uint64_t previous_frame_ = 0;
	bool have_previous_ = false;
};

} /* namespace autoexposure */
