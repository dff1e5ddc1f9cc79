/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/grid_search_controller.h"

#include <cmath>

#include "autoexposure/metrics/sobel_entropy.h"

namespace autoexposure {

namespace {

/* Frames a probe's answer is waited for before it is asked again. */
constexpr std::uint64_t kProbeTimeoutFrames = 20;
/* |ln| exposure-value difference within which a frame counts as taken at the estimate. */
constexpr double kSameExposure = 0.01;

} /* namespace */

GridSearchController::GridSearchController()
{
	parameters_.add({"exposure-levels", 1.0, 256.0, 15.0,
			 "exposure levels, log-spaced over the exposure values the limits reach "
			 "(shutter first, then gain)"},
			&exposure_levels_);
	parameters_.add({"focus-levels", 1.0, 256.0, 14.0,
			 "focus levels, evenly spaced over focus-min..focus-max (one when focus is "
			 "not driven)"},
			&focus_levels_);
	parameters_.add({"working-width", 0.0, 8192.0, 320.0,
			 "luma width the entropy of Sobel gradient runs at after area downsampling "
			 "(0: full size)"},
			&working_width_);
	parameters_.add({"bins", 2.0, 4096.0, 256.0,
			 "histogram bins of the Sobel magnitude over 0..4√2 (the bound on a 0..1 "
			 "image)"},
			&bins_);
	parameters_.add({"hold-frames", 0.0, 10000.0, 5.0,
			 "frames taken at the estimate between two rounds of probe frames"},
			&hold_frames_);
	parameters_.add({"match-tolerance", 0.01, 0.5, 0.25,
			 "a frame counts as taken at a grid cell when its levels are within this "
			 "fraction of a level step of the cell's"},
			&match_tolerance_);
	parameters_.add({"rescan-threshold", 0.0, 1.0, 0.1,
			 "a held frame whose gradient histogram is further than this (1 − BC) from "
			 "the decision's counts as a changed scene (particle-filter: also every "
			 "particle's)"},
			&rescan_threshold_);
	parameters_.add({"rescan-frames", 1.0, 1000.0, 2.0,
			 "held frames in a row beyond rescan-threshold or rescan-entropy-drop that end "
			 "the hold (particle-filter: a full scan at probe-budget 1; under a budget, "
			 "particle rounds or, for sweep, a new scan)"},
			&rescan_frames_);
	parameters_.add({"rescan-entropy-drop", 0.0, 1.0, 0.2,
			 "a held frame whose entropy of Sobel gradient is below (1 − this) × that of the "
			 "decision's cell counts as a changed scene (1: off)"},
			&rescan_entropy_drop_);
	parameters_.add({"seed", 0.0, 4294967295.0, 1.0,
			 "seed of the random draws (particle filter), so runs repeat"},
			&seed_);
	parameters_.add({"budget-frames", 1.0, 100000.0, kDefaultProbeBudgetFrames,
			 "frames of the sliding window probe-budget is kept over"},
			&budget_frames_);
}

void GridSearchController::set_probe_budget(double share)
{
	if (share == probe_budget_)
		return; /* the element repeats it on every property change: keep the window */
	probe_budget_ = share;
	budget_.configure(probe_budget_, static_cast<int>(budget_frames_));
}

CellMeasure GridSearchController::measure(const cv::Mat &luma01) const
{
	CellMeasure m;
	measure(luma01, &m);
	return m;
}

void GridSearchController::measure(const cv::Mat &luma01, CellMeasure *m) const
{
	sobel_gradient_histogram(luma01, static_cast<int>(bins_), kSobelMagnitudeBound, &m->histogram);
	m->entropy = histogram_entropy(m->histogram);
	m->valid = !m->histogram.empty();
}

void GridSearchController::configure(const ExposureLimits &limits, const ExposureSettings &start)
{
	grid_.configure(limits, static_cast<int>(exposure_levels_), static_cast<int>(focus_levels_));
	estimate_ = limits.clamp(start);
	log_.clear();
	round_.clear();
	budget_.configure(probe_budget_, static_cast<int>(budget_frames_));
	seen_probes_.configure(1.0, static_cast<int>(budget_frames_));
	mode_ = Mode::Round;
	held_ = 0;
	decisions_ = 0;
	probe_frames_ = 0;
	has_last_request_ = false;
	configured_ = true;
	off_frames_ = 0;
	reset();
}

int GridSearchController::best_cell(const ProbeSchedule &round)
{
	int best = -1;
	double best_h = -1.0;
	for (int c : round.cells()) {
		const CellMeasure *m = round.measure(c);
		if (m && m->entropy > best_h) {
			best_h = m->entropy;
			best = c;
		}
	}
	return best;
}

ControllerOutput GridSearchController::request(const ExposureSettings &s, bool probe,
					       std::uint64_t frame, ControllerState state)
{
	ControllerOutput out;
	out.has_request = true;
	out.request = s;
	out.state = state;
	log_.push(frame, s, probe);
	budget_.record(probe);
	last_request_ = s;
	last_probe_ = probe;
	has_last_request_ = true;
	return out;
}

void GridSearchController::begin_round(std::uint64_t frame)
{
	round_cells_.clear();
	next_round(&round_cells_);
	round_.start(round_cells_, kProbeTimeoutFrames);
	round_start_ = frame;
	mode_ = Mode::Round;
}

bool GridSearchController::held_frames_moved(const CellMeasure &m,
					    const std::vector<double> &reference,
					    double reference_entropy)
{
	if (reference.empty())
		return false;
	const bool unlike = 1.0 - bhattacharyya_coefficient(m.histogram, reference) > rescan_threshold_;
	const bool poorer = m.entropy < (1.0 - rescan_entropy_drop_) * reference_entropy;
	off_frames_ = unlike || poorer ? off_frames_ + 1 : 0;
	if (off_frames_ < static_cast<int>(rescan_frames_))
		return false;
	off_frames_ = 0;
	return true;
}

bool GridSearchController::taken_at_estimate(const ExposureSettings &taken_with) const
{
	const double ev = exposure_value_us(taken_with), est = exposure_value_us(estimate_);
	const double focus_tol = 1e-3 * std::fabs(grid_.focus(grid_.focus_levels() - 1) - grid_.focus(0));
	return ev > 0.0 && est > 0.0 && std::fabs(std::log(ev / est)) <= kSameExposure &&
	       std::fabs(taken_with.focus - estimate_.focus) <= focus_tol + 1e-12;
}

ControllerOutput GridSearchController::process(const FrameContext &frame)
{
	ControllerOutput out;
	if (!configured_ || !frame.image ||
	    !make_working_image(metric_region(frame), static_cast<int>(working_width_), &working_))
		return out; /* nothing to measure: leave the camera alone */
	measure(working_.luma, &last_measure_);

	const double focus_step = grid_.focus_levels() > 1 ? grid_.focus(1) - grid_.focus(0) : 0.0;
	const bool probe = log_.probe_at(frame.taken_with, frame.frame,
					 match_tolerance_ * std::fabs(focus_step) + 1e-12);
	if (probe)
		probe_frames_++;
	seen_probes_.record(probe);
	const int cell = grid_.cell_of(frame.taken_with, match_tolerance_);

	if (!round_.started())
		begin_round(frame.frame);

	if (mode_ == Mode::Hold) {
		if (taken_at_estimate(frame.taken_with) && !probe) {
			held_++;
			if (held_frame(last_measure_))
				held_ = static_cast<int>(hold_frames_);
		}
		const bool watch = keep_holding();
		if (held_ < static_cast<int>(hold_frames_) || watch) {
			out = request(estimate_, false, frame.frame,
				      watch ? ControllerState::Locked : ControllerState::Converged);
			out.metric = last_measure_.entropy;
			out.probe = probe;
			out.probe_share = seen_probes_.share_used();
			return out;
		}
		begin_round(frame.frame);
	}

	if (cell >= 0)
		round_.offer(cell, last_measure_);
	if (round_.done()) {
		off_frames_ = 0;
		finish_round(round_);
		decisions_++;
		last_round_frames_ = static_cast<int>(frame.frame - round_start_) + 1;
		last_round_cells_ = static_cast<int>(round_.cells().size());
		mode_ = Mode::Hold;
		held_ = 0;
		if (hold_frames_ < 1.0)
			begin_round(frame.frame + 1);
		out = request(estimate_, false, frame.frame, ControllerState::Converged);
	} else {
		/* Over budget, the frame is not spent on a probe: the estimate is held. */
		const bool limited = probes_limited();
		const int next = !limited || budget_.allows() ? round_.next(frame.frame) : -1;
		if (next >= 0)
			out = request(grid_.cell_settings(next), true, frame.frame, ControllerState::Probing);
		else if (has_last_request_ && !limited)
			out = request(last_request_, last_probe_, frame.frame, ControllerState::Probing);
		else
			out = request(estimate_, false, frame.frame, ControllerState::Probing);
	}
	out.metric = last_measure_.entropy;
	out.probe = probe;
	out.probe_share = seen_probes_.share_used();
	return out;
}

} /* namespace autoexposure */
