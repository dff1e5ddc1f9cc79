/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/controller.h"
#include "autoexposure/exposure_allocator.h"
#include "autoexposure/global_sweep.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/nelder_mead.h"
#include "autoexposure/probe_sweep.h"

namespace autoexposure {

/** The pieces of Shin 2019's score on one image (thesis eq. 3.20–3.29). */
struct NoiseAwareScore {
	double gradient = 0.0; /**< L_grad = K_g · E(G)/s(G) over the N_C cells */
	double entropy = 0.0;  /**< L_ent = K_e · −Σ P(k) log2 P(k), 256 bins */
	double noise = 0.0;    /**< L_noise: Immerkær σ of the working image in 8-bit steps */
	double total = 0.0;    /**< α L_grad + (1 − α) L_ent − β L_noise */
};

/** The tunables of the score (see NoiseAwareController's parameter table). */
struct NoiseAwareScoreParams {
	double alpha = 0.4;
	double beta = 0.4;
	double kg = 2.0;
	double ke = 0.125;
	int cells = 100;
	double delta = 0.06;
	double lambda = 1000.0;
	double percentile = 0.1;
	double noise_scale = 255.0;
};

/**
 * Gradient + entropy + noise with Nelder-Mead (Shin et al. 2019; thesis
 * §3.2, Appendix B; ALGORITHMS.md §6).
 *
 * Score, to be maximised:
 *   f(I) = α L_grad + (1 − α) L_ent − β L_noise,   β ≥ 0,
 * the thesis' eq. 3.29 with the sign of the noise term written out: more
 * noise LOWERS the score.
 * - L_grad = K_g · E(G)/s(G): G_j is the mean of Shim's m̄ over cell j of a
 *   √N_C × √N_C grid (gradient_information_cells(); the thesis sums m̄ per
 *   cell, which for equal cells only scales G and cancels in the ratio). E is
 *   the mean, s the population standard deviation. Guard: E ≤ 1e-12 (no
 *   gradient above δ anywhere) gives 0, and s is floored at E/10, so a
 *   perfectly even spread scores K_g·10 rather than ∞.
 * - L_ent = K_e · the entropy over 256 bins of the working image (0..8 bits,
 *   K_e = 1/8 maps it to 0..1).
 * - L_noise = noise-scale · σ, σ = noise_estimate() (Immerkær, p-th
 *   percentile homogeneous mask, τ 15/255 and 240/255) of the working image
 *   (0..1); noise-scale 255 gives σ in 8-bit steps, the thesis' units (BGR8
 *   frames). With β = 0.4 a σ of 1.5 steps costs as much as the entropy
 *   range (1 − α) · 1. Not rescaled to the source resolution: on real
 *   scenes Immerkær's σ of a downsampled frame is mostly fine texture,
 *   which does not shrink with the area averaging, and scaling it by the
 *   downsampling factor made the term dominate and jump between exposures
 *   (measured on Desk/StillLife). It is the noise the metrics see.
 *
 * Search space: one coordinate, x = ln(exposure value, µs), split into
 * shutter and gain by the ExposureAllocator (shutter first). Chosen over the
 * thesis' (E, g) because at a fixed exposure value gain only amplifies the
 * noise (fewer electrons, same brightness), so the best gain for an exposure
 * value is always the least the shutter limit allows — the allocator's
 * split — and a second axis would spend frames (3 each at a 3-frame delay)
 * finding that out.
 *
 * Sweep (`sweep` = 1, not in the papers): a search first asks for a new
 * exposure value on every frame without waiting for the control delay —
 * x0 · r, x0 / r, x0 · r², … (r = sweep-ratio) — and scores each frame with
 * the probe it was taken with; a side stops when its score falls below the
 * probe nearer x0, after sweep-probes, or at a limit. Nelder-Mead then starts
 * from the vertex of the parabola through the best probe and its neighbours
 * (ProbeSweep), with a step of refine-step. At a 3-frame delay the
 * paper's one vertex per setting change costs 3 frames each and could not
 * cover 100× in 20 frames (docs/benchmarks.md). With `global-sweep` (on by
 * default) the first frame starts a wider sweep at once (GlobalSweep:
 * global-ratio, global-falls falls in a row, a clipped / black probe ends
 * its side) instead of first stepping towards mid-grey.
 *
 * One simplex vertex per frame: the controller asks the camera for the
 * vertex NelderMead::ask() names and gives the score of the first frame
 * TAKEN WITH it (FrameContext::taken_with, within match-tolerance) to
 * tell(); frames still taken with an older setting repeat the request and
 * are not scored. The simplex starts at the frame's setting, its value that
 * frame's score, with the second vertex at x0 + ln(1 + h), h from the
 * frame's mean J (0..255) as in Appendix B: h = −J/(255 ε) if J ≥ 128, else
 * (1 − J/255)/ε. Steps are bounded by max-step from the best vertex.
 *
 * When the simplex is smaller than tolerance (or after max-evaluations) the
 * best vertex is held (Converged). The held frames' scores are watched: the
 * reference is the mean of the first reinit-frames held frames; a new search
 * starts only after reinit-frames consecutive frames score below
 * (1 − reinit-drop) · reference, or their mean brightness moved by more than
 * reinit-brightness (a ratio) from the reference brightness. Frames back
 * above (1 − reinit-drop/2) · reference reset the count (hysteresis). On a
 * static scene the reference is what the held setting really scores, so a
 * frame-noise dip never restarts the search — unlike the thesis' periodic
 * resets, which it blames for heavy oscillation.
 *
 * Fallbacks (before a search and while holding): a frame with more than
 * saturated-share of its full-resolution pixels clipped steps down by
 * fallback-step; one with more than dark-share black, a mean below 0.02 or
 * no gradient information steps towards a mean of fallback-target (by the
 * ratio target/mean, at most fallback-step, the full step on black; after
 * a first such step divided by the slope of ln mean against ln exposure
 * value seen between the two last fallback frames, clamped to [0.2, 1], as
 * clipping makes the mean grow slower than the exposure). Before a search,
 * a frame whose mean is more than start-band away from fallback-target also
 * steps towards it. The
 * search starts from the first usable frame. During a search every vertex
 * is scored as it is, clipped or not.
 */
class NoiseAwareController : public Controller
{
public:
	NoiseAwareController();

	const char *name() const override { return "noise-aware"; }
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;

	/** The score of @p luma01 (CV_32F in [0,1]), at whatever size it was reduced to. */
	static NoiseAwareScore score(const cv::Mat &luma01, const NoiseAwareScoreParams &params);

	/** The score parameters as currently set in the table. */
	NoiseAwareScoreParams score_params() const;

	/** The pieces of the last frame's score. */
	const NoiseAwareScore &last_score() const { return last_score_; }
	/** Searches started so far (the first one included). */
	int searches() const { return searches_; }
	const NelderMead &simplex() const { return nm_; }

private:
	enum class Mode { Start, Sweep, Search, Hold };

	ControllerOutput request_ev(double log_ev, const FrameContext &frame, ControllerState state,
				    double metric);
	bool matches(const ExposureSettings &taken_with, double log_ev) const;
	void start_search(double log_ev, double score, double mean);
	/* Leaves Nelder-Mead for a sweep (the search's or the global one). */
	void enter_sweep();
	void start_sweep(double log_ev, double score);
	/* The sweep's next request, or its estimate once it is done. */
	ControllerOutput sweep_step(const FrameContext &frame, double score);
	double init_step(double mean) const;

	ExposureAllocator allocator_{ExposureLimits{}};
	WorkingImage working_;
	NelderMead nm_;
	NoiseAwareScore last_score_;
	Mode mode_ = Mode::Start;
	int searches_ = 0;

	/* The request in flight: log exposure value, frame it was issued after. */
	bool pending_ = false;
	double pending_log_ev_ = 0.0;
	std::uint64_t pending_frame_ = 0;
	ControllerOutput pending_out_;

	ProbeSweep sweep_;
	/* The global start-up sweep, on sweep_ (no fine stage: Nelder-Mead refines). */
	GlobalSweep global_;
	bool refining_ = false; /* the sweep's estimate is asked for; NM starts from its frame */
	/* The sweep has ended: the frame it ended on, and whether probes still in
	 * flight are being scored (their frames come anyway, with the control delay). */
	std::uint64_t sweep_end_frame_ = 0;
	bool sweep_ended_ = false;
	/* The sweep's best probe, held instead of Nelder-Mead's best when that scored lower. */
	bool have_sweep_best_ = false;
	double sweep_best_log_ev_ = 0.0;
	double sweep_best_score_ = 0.0;

	/* The last fallback frame: its log exposure value and mean. */
	bool fallback_valid_ = false;
	double fallback_x_ = 0.0;
	double fallback_mean_ = 0.0;

	/* Holding: the held vertex and what it scores. */
	double held_log_ev_ = 0.0;
	double reference_ = 0.0;
	double reference_mean_ = 0.0;
	double reference_sum_ = 0.0;
	double reference_mean_sum_ = 0.0;
	int reference_frames_ = 0;
	int below_frames_ = 0;

	/* Tunables (see the parameter table for meaning and range). */
	double alpha_ = 0.4;
	double beta_ = 0.4;
	double kg_ = 2.0;
	double ke_ = 0.125;
	double cells_ = 100.0;
	double delta_ = 0.06;
	double lambda_ = 1000.0;
	double percentile_ = 0.1;
	double noise_scale_ = 255.0;
	double working_width_ = 320.0;
	double epsilon_ = 1.7;
	double max_step_ = 4.0;
	double tolerance_ = 0.1;
	double max_evaluations_ = 12.0;
	double reinit_drop_ = 0.1;
	double reinit_frames_ = 3.0;
	double reinit_brightness_ = 1.5;
	double match_tolerance_ = 0.01;
	double saturated_share_ = 0.5;
	double dark_share_ = 0.5;
	double fallback_step_ = 16.0;
	double fallback_target_ = 0.5;
	double start_band_ = 1.6;
	bool use_sweep_ = true;
	double sweep_ratio_ = 2.0;
	double sweep_probes_ = 6.0;
	double sweep_falls_ = 1.0;
	double refine_step_ = 1.1;
};

} /* namespace autoexposure */
