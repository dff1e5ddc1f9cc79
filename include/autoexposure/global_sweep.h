/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include "autoexposure/parameters.h"
#include "autoexposure/probe_sweep.h"

namespace autoexposure {

/**
 * The global start-up sweep of the gradient controllers (gamma, gradient
 * ascent, noise-aware; not in the papers): on the first frame a coarse
 * pipelined ProbeSweep of the controller's score (global-ratio apart,
 * global-falls falls in a row, global-probes a side), no side beyond a start
 * frame clipped past the saturated share (black past the dark share); a
 * probe clipped (black) beyond the centre closes its side too, since equal
 * zeros of a score never count as falls; once it is done, optionally a fine
 * sweep of global-fine-ratio around its best probe. The controller supplies
 * each frame's score and shares, and does its own hand-over of estimate().
 *
 * The ProbeSweep is the controller's (gamma and noise-aware run their other
 * sweeps on the same one); this piece owns the parameters, the stages and
 * the close rules.
 */
class GlobalSweep
{
public:
	/** What differs between the controllers: their defaults and extra parameters. */
	struct Options {
		/** Text of global-sweep: what the controller does with the estimate. */
		const char *description = "";
		/** The controller's dark-share (black share that closes the darker side). */
		const double *dark_share = nullptr;
		/** The controller's saturated-share; null: the sweep's own
		 * global-saturated-share (default below) is registered instead. */
		const double *saturated_share = nullptr;
		double saturated_share_default = 0.9;
		/** global-drop is registered, with this default (else no deep-fall stop). */
		bool drop = true;
		double drop_default = 0.0;
		/** global-fine-ratio is registered (else no fine stage). */
		bool fine = true;
	};

	/** A frame as the sweep sees it: taken at @p log_ev (ln EV), its score and shares. */
	struct Frame {
		double log_ev = 0.0;
		double score = 0.0;
		double saturated_fraction = 0.0;
		double dark_fraction = 0.0;
	};

	/** Registers the global-* parameters into @p table, in one order for all controllers. */
	void add_parameters(ParameterTable *table, const Options &options);

	/** From configure(): nothing running; pending when global-sweep is on. */
	void reset();

	/** The next frame is to start the sweep. */
	bool pending() const { return pending_; }
	/** The coarse or the fine stage runs. */
	bool running() const { return stage_ != Stage::Off; }
	/** global-ratio: the coarse stage's exposure-value ratio between neighbouring probes. */
	double ratio() const { return ratio_; }
	/** The last sweep went on to a fine stage (its estimate is the fine one). */
	bool refined() const { return refined_; }

	/**
	 * Starts the coarse stage on @p sweep at @p frame, probes within the
	 * camera's [@p min_log_ev, @p max_log_ev], narrowed to the frame itself
	 * on a side it is mostly clipped / black.
	 */
	void start(ProbeSweep *sweep, const Frame &frame, double min_log_ev, double max_log_ev);

	/**
	 * Scores @p frame's probe in @p sweep (within @p tolerance ln EV) and,
	 * while running, closes a side at a clipped / black probe beyond the
	 * centre and goes on from a done coarse stage to the fine one; stops
	 * running once @p sweep is done. Then sweep->estimate() is the hand-over.
	 */
	void observe(ProbeSweep *sweep, const Frame &frame, double tolerance);

private:
	enum class Stage { Off, Coarse, Fine };
	double saturated_share() const { return saturated_share_ ? *saturated_share_ : own_saturated_share_; }

	const double *dark_share_ = nullptr;
	const double *saturated_share_ = nullptr;
	bool pending_ = false;
	bool refined_ = false;
	Stage stage_ = Stage::Off;
	double centre_ = 0.0; /* ln EV */
	double min_log_ev_ = 0.0, max_log_ev_ = 0.0;

	/* Tunables (see add_parameters for meaning and range); those a
	 * controller does not register keep these values. */
	bool enabled_ = true;
	double ratio_ = 2.5;
	double probes_ = 10.0;
	double falls_ = 3.0;
	double drop_ = 0.0;
	double fine_ratio_ = 0.0;
	double own_saturated_share_ = 0.9;
};

} /* namespace autoexposure */
