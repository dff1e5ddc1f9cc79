/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include "autoexposure/bracket_search.h"
#include "autoexposure/controller.h"
#include "autoexposure/decision_memory.h"
#include "autoexposure/exposure_allocator.h"
#include "autoexposure/global_sweep.h"
#include "autoexposure/metrics/gradient_information.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/probe_sweep.h"

namespace autoexposure {

/**
 * Shim's gradient-information exposure control (ALGORITHMS.md §3–4): the
 * frame's luma is mapped through 7 γ anchors, Shim's gradient information
 * M(γ) is measured for each, a 5th-order polynomial fitted (QR on a scaled
 * Vandermonde matrix) and maximised on the anchor range → γ̂. γ̂ < 1 means a
 * brighter image would hold more gradient information, so exposure rises.
 *
 * - Linear (Shim 2014): EV' = EV (1 + α K_p (1 − γ̂)), α = ½ if γ̂ ≥ 1 else 1.
 * - Non-linear (Shim 2019): R = d tan((2 − γ̂) atan(1/d) − atan(1/d)) + 1,
 *   EV' = EV (1 + α K_p (R − 1)).
 *
 * EV is what the frame was taken with; frames taken with the setting the
 * last move was decided on are still in flight and repeat that request.
 * Frames mostly clipped or mostly dark, or with almost no gradient
 * information (all black, all white, flat), take a brightness step instead
 * so the loop never stalls: the γ mapping cannot see detail that is
 * already clipped. Because the paper's gains move at most 18 % per update,
 * a search (fast start) takes larger steps first: the exposure ratio γ̂
 * stands for at the frame's mean, bisecting between exposures seen too
 * dark and too bright, until γ̂ converges (docs/elements.md).
 *
 * Refinement (`refine` = 1, on by default, not in the papers): γ-mapping
 * cannot imitate what a real exposure change clips, so on scenes with much
 * of the frame near clipping γ̂ = 1 lies below M's maximum (bridge: 18 ms
 * against 28 ms; builtin: 53 against 100 ms). Once γ̂ converges, a
 * ProbeSweep of real exposures measures M at γ = 1 around that point and
 * the parabola's vertex is held until M drops by refine-drop. By default it
 * probes brighter exposures only, in steps of 1.12, and stops a side at the
 * parabola's predicted peak so that the probes in flight stay near it.
 */
class GammaController : public Controller
{
public:
	enum class Update { Linear, Nonlinear };

	explicit GammaController(Update update);

	const char *name() const override;
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;

	/** The γ anchors the metric is sampled at (Shim 2014 §IV), ascending. */
	static const std::vector<double> &anchors();

	/**
	 * γ̂ from M sampled at @p gammas (ascending, at most 16 samples): the
	 * maximum of the least-squares 5th-order fit on [gammas.front(),
	 * gammas.back()]; the best sample instead when the fit is not concave
	 * from the best sample to its maximum, the maximum is not between the
	 * best sample's neighbours, or its value is far from the best sample's;
	 * 1 when all samples are equal.
	 */
	static double best_gamma(const std::vector<double> &gammas, const std::vector<double> &metric);

	/** Exposure-value factor for @p gamma_hat under the configured update (uncapped). */
	double update_factor(double gamma_hat) const;

	/** γ̂ of the last frame that had enough information to fit, 1 before any. */
	double last_gamma() const { return last_gamma_; }

private:
	/* Gamma: the papers' update (and the search); Sweep: probing real
	 * exposures around γ̂'s fixed point; Settle: waiting for the sweep's
	 * estimate; Held: holding it. */
	enum class Mode { Gamma, Sweep, Settle, Held };

	double frame_mean(const FrameContext &frame) const;
	/* The refinement's decision for @p frame with M (γ = 1) @p metric. */
	ControllerOutput refine_step(const FrameContext &frame, double metric);
	/* The frame at @p log_ev with M (γ = 1) @p metric, as the global sweep sees it. */
	GlobalSweep::Frame global_frame(double log_ev, double metric) const;
	/* Starts the global start-up sweep at @p start (global-sweep). */
	void start_global_sweep(const GlobalSweep::Frame &start);

	Update update_;
	ExposureAllocator allocator_{ExposureLimits{}};
	WorkingImage working_;
	GradientInformationParams metric_params_;
	std::size_t unit_anchor_ = 0; /**< index of γ = 1 in anchors() */
	double last_gamma_ = 1.0;
	BracketSearch search_; /**< the fast-start search */
	/* The last decision that moved the exposure, the EV and frame it was made at. */
	DecisionMemory decisions_;

	/* The refinement after γ̂ converged (refine = 1). */
	Mode mode_ = Mode::Gamma;
	ProbeSweep sweep_;
	double request_log_ev_ = 0.0; /**< ln EV of the last request */
	std::uint64_t request_frame_ = 0;
	double reference_sum_ = 0.0;
	int reference_frames_ = 0;
	int below_frames_ = 0;
	/* The global start-up sweep, on sweep_ in Mode::Sweep; its estimate is
	 * held as the refinement's. */
	GlobalSweep global_;
	std::vector<double> information_; /**< M per γ anchor of the last frame, reused */

	/* Tunables (see the parameter table for meaning and range). */
	double delta_ = 0.06;
	double lambda_ = 1000.0;
	double kp_ = 0.2;
	double d_ = 0.5;
	double working_width_ = 320.0;
	double max_step_ = 4.0;
	double converged_band_ = 0.05;
	double min_information_ = 1e-3;
	bool fast_start_ = true;
	bool refine_ = true;
	double refine_ratio_ = 1.12;
	double refine_probes_ = 8.0;
	bool refine_down_ = false;
	bool refine_predict_ = true;
	double refine_drop_ = 0.2;
	double saturated_share_ = 0.5;
	double dark_share_ = 0.5;
};

} /* namespace autoexposure */
