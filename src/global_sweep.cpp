/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/global_sweep.h"

namespace autoexposure {

void GlobalSweep::add_parameters(ParameterTable *table, const Options &options)
{
	dark_share_ = options.dark_share;
	saturated_share_ = options.saturated_share;
	table->add_switch("global-sweep", true,
			options.description,
			&enabled_);
	table->add({"global-ratio", 1.05, 16.0, 2.5,
		    "exposure-value ratio between neighbouring probes of the global sweep"},
		   &ratio_);
	table->add({"global-probes", 1.0, 32.0, 10.0, "probes per side of the global sweep at most"},
		   &probes_);
	table->add({"global-falls", 1.0, 4.0, 3.0,
		    "falls of the score in a row (each probe below the one nearer the centre) that "
		    "stop a side of the global sweep"},
		   &falls_);
	drop_ = 0.0;
	if (options.drop)
		table->add({"global-drop", 0.0, 1.0, options.drop_default,
			    "> 0: a probe of the global sweep that falls below this fraction of the best "
			    "score so far ends its side at once (a cliff, not a dip); 0: only global-falls"},
			   &drop_);
	fine_ratio_ = 0.0;
	if (options.fine)
		table->add({"global-fine-ratio", 0.0, 4.0, 1.15,
			    "> 1: once the global sweep is done, a second pipelined sweep of this ratio "
			    "around its best probe (no further than one global-ratio step, a side "
			    "stopping at its first fall) gives the estimate; 0: the coarse sweep's "
			    "estimate"},
			   &fine_ratio_);
	if (!saturated_share_)
		table->add({"global-saturated-share", 0.0, 1.0, options.saturated_share_default,
			    "share of clipped samples beyond which a frame ends the global sweep's "
			    "brighter side"},
			   &own_saturated_share_);
}

void GlobalSweep::reset()
{
	pending_ = enabled_;
	stage_ = Stage::Off;
}

void GlobalSweep::start(ProbeSweep *sweep, const Frame &frame, double min_log_ev, double max_log_ev)
{
	/* Brighter than a mostly clipped frame, or darker than a mostly black
	 * one, the score only falls: that side is closed from the start. */
	const double lower = frame.dark_fraction > *dark_share_ ? frame.log_ev : min_log_ev;
	const double upper = frame.saturated_fraction > saturated_share() ? frame.log_ev : max_log_ev;
	sweep->set_drop(drop_);
	sweep->start(frame.log_ev, frame.score, ratio_, static_cast<int>(probes_), lower, upper,
		     static_cast<int>(falls_));
	pending_ = false;
	refined_ = false;
	stage_ = Stage::Coarse;
	centre_ = frame.log_ev;
	min_log_ev_ = min_log_ev;
	max_log_ev_ = max_log_ev;
}

void GlobalSweep::observe(ProbeSweep *sweep, const Frame &frame, double tolerance)
{
	sweep->observe(frame.log_ev, frame.score, tolerance);
	if (stage_ == Stage::Coarse) {
		/* A mostly clipped (black) probe ends its side: the score only falls
		 * beyond it, and equal zeros never count as falls (gradient-ascent
		 * without it: 12 of 14 runs, docs/benchmarks.md). */
		if (frame.log_ev > centre_ + tolerance &&
		    frame.saturated_fraction > saturated_share())
			sweep->close(true);
		if (frame.log_ev < centre_ - tolerance &&
		    frame.dark_fraction > *dark_share_)
			sweep->close(false);
		if (sweep->done() && fine_ratio_ > 1.0) {
			/* Around the best probe, within one coarse step each way; no
			 * prediction stop (with it: identical frames, docs/benchmarks.md). */
			sweep->refine_around_best(fine_ratio_, min_log_ev_, max_log_ev_);
			stage_ = Stage::Fine;
			refined_ = true;
		}
	}
	if (sweep->done())
		stage_ = Stage::Off;
}

} /* namespace autoexposure */
