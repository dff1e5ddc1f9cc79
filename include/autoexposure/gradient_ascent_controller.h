/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/camera_response.h"
#include "autoexposure/bracket_search.h"
#include "autoexposure/controller.h"
#include "autoexposure/decision_memory.h"
#include "autoexposure/exposure_allocator.h"
#include "autoexposure/global_sweep.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/probe_sweep.h"

namespace autoexposure {

/**
 * Zhang, Forster & Scaramuzza 2017's soft-percentile gradient ascent
 * (ALGORITHMS.md §5, thesis §3.1 eq. 3.14–3.19).
 *
 * Metric, on the working image L (luma in [0,1], area-downsampled to
 * `working-width`): G(i) = |∇L(i)|² with ∇ the 3×3 Sobel divided by 4 (a
 * full-range step edge has G = 1; G ≤ 2), i.e. the *squared* magnitude the
 * thesis' eq. 3.17 differentiates (∂G/∂Δt = 2 ∇I·∇(∂I/∂Δt)).
 * M = Σ W(rank i) G(i), W the soft-percentile weights (p, k), ranked by a
 * histogram (soft_percentile_value_weights), Σ W = 1: M is a weighted mean,
 * independent of resolution and bit depth.
 *
 * Derivative: with J(I) = Δt ∂I/∂Δt = 1/g′(I) from the camera response,
 * D = Δt ∂M/∂Δt = Σ W(i) · 2 ∇L(i)·∇J(i) (weights held at their ranks, as
 * the paper does). A clipped sample no longer responds to exposure: with
 * `clipped-samples`, a working pixel whose block has a share c of its
 * full-resolution samples at the top code has J = (1 − c) J(L_u), L_u =
 * (L − c)/(1 − c) the mean of the others, so at the edge of a clipped area
 * ∇J opposes ∇L and the derivative turns negative, which the official
 * code's J (non-zero at full scale) never does. Samples with G = 0 that
 * are saturated (L ≥ 0.98) or black (L ≤ 0.02) get the thesis' −2 / +2,
 * here in units of M (−2M / +2M: a linear, unclipped pixel has
 * Δt ∂G/∂Δt = 2G), so the term does not depend on the gradient scale.
 * `saturation-term` (the 2) defaults to 0: on mostly clipped frames the
 * term pulls D negative where M still rises (builtin, MtTamWest: without
 * it D/M crosses zero at M's peak, docs/benchmarks.md).
 *
 * Update (multiplicative, in log space, scale free): the thesis'
 * Δt' = Δt + γ ∂M/∂Δt becomes ln Δt' = ln Δt + γ D / M = ln Δt + γ
 * ∂ln M/∂ln Δt, capped by `max-step` (authors: ±10 % per frame) and held
 * within `converged-band` (or when the step is under 1 %). When the slope
 * changes sign between two analysed exposures the step goes to the
 * secant's zero between them instead (a sharp peak would otherwise turn
 * γ·slope into a ±max-step limit cycle). Applied to the exposure value (shutter · gain),
 * split by the ExposureAllocator.
 *
 * As in GammaController: frames taken with the setting the last move was
 * decided on are in flight and repeat that decision; a search (fast start)
 * steps by up to `search-max-step`, growing while the sign stays and
 * bisecting the bracket of exposures seen asking for more and for less, then
 * hands over to the capped update — at ±10 % per decision and a 3-frame
 * delay, 100× would take ~190 frames. Fallbacks, with the shares counted at
 * full resolution (WorkingImage, never the downsampled mean): more than
 * `saturated-share` clipped → step down by search-max-step; more than
 * `dark-share` black and D > 0 → step up by it; M < `min-metric` (black,
 * white, flat) → towards mid-grey by the mean.
 *
 * With `global-sweep` (not in the paper), the first frame starts a pipelined
 * sweep of measured M instead (GlobalSweep: one new exposure value per frame, ratio
 * `global-ratio`; no side brighter than a frame clipped beyond
 * `saturated-share`, none darker than one black beyond `dark-share`; a side
 * stops after `global-falls` falls in a row): M has
 * several local maxima on scenes with bright areas and a local ascent keeps
 * the one it starts near. The search then starts at the sweep's estimate,
 * its steps within the sweep's ratio, so that the ascent begins in the best
 * probe's basin; frames still in flight with other probes are not analysed.
 * A probe clipped (black) beyond those shares also ends its side. With `global-fine-ratio` a second, finer sweep around the best
 * probe (within one coarse step) gives the estimate instead, and the capped
 * update tracks it without a search: a peak next to a clipping cliff is
 * narrower (95 % of M within ×1.2) than a coarse step.
 */
class GradientAscentController : public Controller
{
public:
	GradientAscentController();

	const char *name() const override { return "gradient-ascent"; }
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;

	/** The inverse response g whose g′ gives ∂I/∂Δt (default builtin:default, linear). */
	void set_response(const CameraResponse &response) override;
	const CameraResponse &response() const { return response_; }

	/** M and D = Δt ∂M/∂Δt of one working image. */
	struct Analysis {
		double metric = 0.0;     /**< M = Σ W G */
		double derivative = 0.0; /**< D = Δt ∂M/∂Δt, saturation terms included */
		double slope = 0.0;      /**< D / M = ∂ln M/∂ln Δt (0 when M = 0) */
	};

	/** Analysis of @p luma01 (CV_32FC1, [0,1]) with the current parameters and
	 * response, J from the working level alone. */
	Analysis analyse(const cv::Mat &luma01);

	/** Analysis of @p working made from @p source: with `clipped-samples`, J
	 * counts the source samples at the top code of each working pixel. */
	Analysis analyse(const WorkingImage &working, const ImageView &source);

	/** M alone (no response needed): the closed-loop oracle's metric. */
	static double metric(const cv::Mat &luma01, double p = 0.7, double k = 5.0);

	/** The analysis of the last frame that was analysed (not one in flight). */
	const Analysis &last_analysis() const { return last_; }

private:
	void build_table();
	/* M and D from working_ luma @p luma01 and J in jimg_. */
	Analysis analyse_with_j(const cv::Mat &luma01);

	ExposureAllocator allocator_{ExposureLimits{}};
	CameraResponse response_;
	WorkingImage working_;
	/* J(v) = 1/g′(v) at v = j / kTableSize. */
	std::vector<float> j_table_;
	/* Scratch images (jx_, jy_: one row each, but for the reference kernels). */
	cv::Mat gx_, gy_, jimg_, jx_, jy_, clipped_;
	std::vector<float> g_, w_;
	Analysis last_;

	/* One frame of the global sweep: the next probe or, when done, its estimate. */
	ControllerOutput global_sweep_step(const FrameContext &frame, double log_ev);

	BracketSearch search_;
	DecisionMemory decisions_;
	ProbeSweep sweep_;
	GlobalSweep global_; /* the start-up sweep on sweep_ */
	/* After the sweep: the estimate asked for (ln EV) and since which frame;
	 * frames taken otherwise are probes still in flight. */
	bool awaiting_estimate_ = false;
	double estimate_log_ev_ = 0.0;
	std::uint64_t estimate_frame_ = 0;
	ControllerOutput estimate_out_;
	/* The search after the sweep steps at most by the sweep's ratio. */
	bool narrow_search_ = false;
	/* The last analysed (ln EV, slope) for the secant across a sign change. */
	bool have_previous_ = false;
	double previous_log_ev_ = 0.0;
	double previous_slope_ = 0.0;

	/* Tunables (see the parameter table for meaning and range). */
	double p_ = 0.7;
	double k_ = 5.0;
	double step_ = 0.8;
	double max_step_ = 1.1;
	double search_max_step_ = 8.0;
	double working_width_ = 320.0;
	bool clipped_samples_ = true;
	double saturation_term_ = 0.0;
	double converged_band_ = 0.3;
	double min_metric_ = 1e-6;
	bool fast_start_ = true;
	bool search_secant_ = true;
	double saturated_share_ = 0.9;
	double dark_share_ = 0.5;
	double bins_ = 4096.0;
};

} /* namespace autoexposure */
