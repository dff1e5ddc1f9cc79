/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/noise_aware_controller.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "autoexposure/metrics/gradient_information.h"
#include "autoexposure/metrics/image_entropy.h"
#include "autoexposure/metrics/noise_estimate.h"

namespace autoexposure {

namespace {

/* s(G) is floored at E(G) / this: an even spread scores K_g times it. */
constexpr double kMaxGradientRatio = 10.0;
/* Below this mean a frame is too dark to search from. */
constexpr double kDarkMean = 0.02;
constexpr double kBlackMean = 1e-6;

} /* namespace */

NoiseAwareController::NoiseAwareController()
{
	parameters_.add({"alpha", 0.0, 1.0, 0.4,
			 "α: weight of the gradient term; the entropy term gets 1 − α"},
			&alpha_);
	parameters_.add({"beta", 0.0, 10.0, 0.4,
			 "β ≥ 0: weight of the noise term, which is SUBTRACTED (more noise, lower score)"},
			&beta_);
	parameters_.add({"kg", 0.0, 100.0, 2.0,
			 "K_g: scale of the gradient term K_g · mean/std of the cell gradient information"},
			&kg_);
	parameters_.add({"ke", 0.0, 10.0, 0.125,
			 "K_e: scale of the entropy term (bits over 256 bins; 1/8 maps 0..8 to 0..1)"},
			&ke_);
	parameters_.add({"cells", 1.0, 4096.0, 100.0,
			 "N_C: cells of the gradient term, a round(√N_C) × round(√N_C) grid"},
			&cells_);
	parameters_.add({"delta", 0.0, 0.99, 0.06,
			 "δ of Shim's m̄ on the Sobel magnitude normalised by 4√2"},
			&delta_);
	parameters_.add({"lambda", 1.0, 1.0e6, 1000.0, "λ of Shim's log mapping m̄"}, &lambda_);
	parameters_.add({"percentile", 0.0, 1.0, 0.1,
			 "p: pixels whose gradient is at or below this percentile (of the unsaturated "
			 "ones) count as homogeneous for the noise estimate"},
			&percentile_);
	parameters_.add({"noise-scale", 0.0, 65535.0, 255.0,
			 "L_noise = noise-scale · Immerkær σ of the working image (0..1): 255 gives σ "
			 "in 8-bit steps"},
			&noise_scale_);
	parameters_.add({"working-width", 0.0, 8192.0, 320.0,
			 "largest luma width the score runs at, after area downsampling by a whole "
			 "factor (0: full size)"},
			&working_width_);
	parameters_.add({"init-step", 1.0, 100.0, 1.7,
			 "ε of Appendix B: the second simplex vertex is x0 · (1 + h), h = −J/(255 ε) for "
			 "a mean J ≥ 128, else (1 − J/255)/ε"},
			&epsilon_);
	parameters_.add({"max-step", 1.01, 64.0, 4.0,
			 "largest ratio between a simplex point and the best vertex's exposure value"},
			&max_step_);
	parameters_.add({"tolerance", 0.001, 1.0, 0.1,
			 "simplex size (largest |ln exposure value| difference from the best vertex) "
			 "below which the best vertex is held (converged)"},
			&tolerance_);
	parameters_.add({"max-evaluations", 2.0, 1000.0, 12.0,
			 "frames scored per search before the best vertex is held anyway"},
			&max_evaluations_);
	parameters_.add({"reinit-drop", 0.0, 1.0, 0.1,
			 "held: a score below (1 − reinit-drop) × the held reference for reinit-frames "
			 "frames in a row starts a new search; above (1 − reinit-drop/2) × it resets "
			 "the count (hysteresis)"},
			&reinit_drop_);
	parameters_.add({"reinit-frames", 1.0, 100.0, 3.0,
			 "held frames averaged into the reference, and consecutive frames a drop must "
			 "last to start a new search"},
			&reinit_frames_);
	parameters_.add({"reinit-brightness", 1.0, 100.0, 1.5,
			 "held: a mean brightness this ratio away from the reference's, for "
			 "reinit-frames frames, also starts a new search (1: off)"},
			&reinit_brightness_);
	parameters_.add({"match-tolerance", 1e-6, 0.5, 0.01,
			 "|ln| exposure-value difference up to which a frame counts as taken with the "
			 "setting asked for"},
			&match_tolerance_);
	parameters_.add({"saturated-share", 0.0, 1.0, 0.5,
			 "before a search and while holding: share of clipped pixels (full resolution) "
			 "above which the frame steps down by fallback-step"},
			&saturated_share_);
	parameters_.add({"dark-share", 0.0, 1.0, 0.5,
			 "before a search and while holding: share of black pixels above which the "
			 "frame steps towards fallback-target"},
			&dark_share_);
	parameters_.add({"fallback-step", 1.01, 1000.0, 16.0,
			 "largest exposure-value ratio of a fallback step"},
			&fallback_step_);
	parameters_.add({"fallback-target", 0.05, 0.95, 0.5,
			 "mean brightness a dark or flat frame's fallback step aims at"},
			&fallback_target_);
	parameters_.add_switch("sweep", true,
			"on: a search starts with a sweep, one new exposure value per frame without "
			"waiting for the control delay (x0 · r^±1, ±2, … alternately), each side "
			"stopping when its score falls; Nelder-Mead then starts at the parabola's "
			"vertex through the best probe and its neighbours with a step of refine-step. "
			"off: Nelder-Mead from the frame at hand with the Appendix B step",
			&use_sweep_);
	GlobalSweep::Options global;
	global.description =
		"on: the first frame starts a sweep at once (no fallback towards mid-grey "
		"first), global-ratio apart, a side stopping after global-falls falls in a "
		"row or at a probe clipped beyond saturated-share / black beyond dark-share; "
		"Nelder-Mead then refines its estimate as after sweep";
	global.dark_share = &dark_share_;
	global.saturated_share = &saturated_share_;
	global.drop = false;
	global.fine = false;
	global_.add_parameters(&parameters_, global);
	parameters_.add({"sweep-ratio", 1.05, 16.0, 2.0,
			 "exposure-value ratio r between neighbouring probes of the sweep"},
			&sweep_ratio_);
	parameters_.add({"sweep-probes", 1.0, 32.0, 6.0,
			 "probes per side of the sweep at most (6 at ratio 2: ×64 each way)"},
			&sweep_probes_);
	parameters_.add({"sweep-falls", 1.0, 4.0, 1.0,
			 "falls in a row (each probe scoring below the one nearer the centre) that stop "
			 "a side of the sweep: 2 passes a single dip of a score with several peaks, "
			 "at a probe more per side"},
			&sweep_falls_);
	parameters_.add({"refine-step", 1.01, 4.0, 1.1,
			 "ratio of Nelder-Mead's second vertex to the sweep's estimate; its points "
			 "stay within refine-step² of the best vertex"},
			&refine_step_);
	parameters_.add({"start-band", 1.0, 100.0, 1.6,
			 "a search starts only from a frame whose mean is within this ratio of "
			 "fallback-target; farther, the frame steps towards it first (1: off). Not "
			 "applied while holding"},
			&start_band_);
}

NoiseAwareScoreParams NoiseAwareController::score_params() const
{
	NoiseAwareScoreParams p;
	p.alpha = alpha_;
	p.beta = beta_;
	p.kg = kg_;
	p.ke = ke_;
	p.cells = static_cast<int>(std::lround(cells_));
	p.delta = delta_;
	p.lambda = lambda_;
	p.percentile = percentile_;
	p.noise_scale = noise_scale_;
	return p;
}

NoiseAwareScore NoiseAwareController::score(const cv::Mat &luma01,
					    const NoiseAwareScoreParams &params)
{
	NoiseAwareScore s;
	if (luma01.empty() || luma01.type() != CV_32FC1)
		return s;
	const int side = std::max(1, static_cast<int>(std::lround(std::sqrt(std::max(1, params.cells)))));
	GradientInformationParams gp;
	gp.delta = params.delta;
	gp.lambda = params.lambda;
	thread_local std::vector<double> cells; /* no allocation per frame */
	gradient_information_cells(luma01, side, side, gp, &cells);
	double mean = 0.0;
	for (double c : cells)
		mean += c;
	mean /= static_cast<double>(cells.size());
	double var = 0.0;
	for (double c : cells)
		var += (c - mean) * (c - mean);
	const double sd = std::sqrt(var / static_cast<double>(cells.size()));
	if (mean > 1e-12)
		s.gradient = params.kg * mean / std::max(sd, mean / kMaxGradientRatio);

	s.entropy = params.ke * image_entropy(luma01, 256);

	NoiseEstimateParams np;
	np.homogeneous_percentile = params.percentile;
	s.noise = params.noise_scale * noise_estimate(luma01, np);

	s.total = params.alpha * s.gradient + (1.0 - params.alpha) * s.entropy - params.beta * s.noise;
	return s;
}

void NoiseAwareController::configure(const ExposureLimits &limits, const ExposureSettings &start)
{
	(void)start;
	allocator_ = ExposureAllocator(limits);
	nm_.stop();
	mode_ = Mode::Start;
	pending_ = false;
	searches_ = 0;
	global_.reset();
	sweep_ended_ = false;
	have_sweep_best_ = false;
}

double NoiseAwareController::init_step(double mean) const
{
	const double j = std::clamp(mean, 0.0, 1.0) * 255.0;
	const double h = j >= 128.0 ? -(j / 255.0) / epsilon_ : (1.0 - j / 255.0) / epsilon_;
	return std::log1p(h);
}

void NoiseAwareController::start_search(double log_ev, double score, double mean)
{
	NelderMeadOptions o;
	o.lower = {std::log(allocator_.min_exposure_value_us())};
	o.upper = {std::log(allocator_.max_exposure_value_us())};
	o.max_step = {std::log(max_step_)};
	/* The frame at hand is the first vertex; NelderMead minimises. */
	nm_.start({log_ev}, -score, {init_step(mean)}, o);
	have_sweep_best_ = false;
	mode_ = Mode::Search;
	searches_++;
}

void NoiseAwareController::enter_sweep()
{
	nm_.stop();
	mode_ = Mode::Sweep;
	searches_++;
	refining_ = false;
	sweep_ended_ = false;
}

void NoiseAwareController::start_sweep(double log_ev, double score)
{
	enter_sweep();
	sweep_.start(log_ev, score, sweep_ratio_, static_cast<int>(sweep_probes_),
		     std::log(allocator_.min_exposure_value_us()),
		     std::log(allocator_.max_exposure_value_us()), static_cast<int>(sweep_falls_));
}

ControllerOutput NoiseAwareController::sweep_step(const FrameContext &frame, double score)
{
	const double x = std::log(exposure_value_us(frame.taken_with));
	/* The global sweep's rules apply while it runs; the search's sweep only
	 * scores its probes. */
	global_.observe(&sweep_, {x, score, working_.saturated_fraction, working_.dark_fraction},
			match_tolerance_);
	if (sweep_.done()) {
		if (!sweep_ended_) {
			sweep_ended_ = true;
			sweep_end_frame_ = frame.frame;
		}
		/* Probes still in flight lie beyond a fall, but a score with several
		 * peaks may rise again there: score them as their frames arrive,
		 * asking for the estimate meanwhile (without it, StillLife from
		 * 1/100× converges at frame 28, docs/benchmarks.md). */
		const double estimate = sweep_.estimate();
		if (sweep_.in_flight() > 0 &&
		    !matches(frame.taken_with, estimate) &&
		    frame.frame - sweep_end_frame_ <= kMaxInFlightFrames) {
			ControllerOutput o = request_ev(estimate, frame, ControllerState::Searching, score);
			pending_ = false;
			return o;
		}
		sweep_ended_ = false;
		have_sweep_best_ = true;
		sweep_best_log_ev_ = sweep_.best(&sweep_best_score_);
		mode_ = Mode::Search;
		refining_ = true;
		return request_ev(estimate, frame, ControllerState::Searching, score);
	}
	ControllerOutput o = request_ev(sweep_.next(), frame, ControllerState::Searching, score);
	pending_ = false; /* the next frame asks for the next probe, not for this one */
	return o;
}

bool NoiseAwareController::matches(const ExposureSettings &taken_with, double log_ev) const
{
	const double ev = exposure_value_us(taken_with);
	return ev > 0.0 && std::fabs(std::log(ev) - log_ev) <= match_tolerance_;
}

ControllerOutput NoiseAwareController::request_ev(double log_ev, const FrameContext &frame,
						  ControllerState state, double metric)
{
	ControllerOutput out;
	out.request = allocator_.split(std::exp(log_ev), frame.taken_with.focus);
	out.has_request = true;
	out.metric = metric;
	out.state = state;
	pending_ = true;
	pending_log_ev_ = std::log(exposure_value_us(out.request));
	pending_frame_ = frame.frame;
	pending_out_ = out;
	return out;
}

ControllerOutput NoiseAwareController::process(const FrameContext &frame)
{
	ControllerOutput out;
	const ImageView region = metric_region(frame);
	if (!frame.image ||
	    !make_working_image(region, static_cast<int>(working_width_), &working_))
		return out; /* nothing to measure: leave the camera alone */
	const double ev_us = exposure_value_us(frame.taken_with);
	if (!(ev_us > 0.0))
		return out;

	last_score_ = score(working_.luma, score_params());
	const double s = last_score_.total;
	const double x = std::log(ev_us);

	/* Only a frame taken with the setting asked for is scored; those still
	 * in flight repeat the request. A request never seen is given up. */
	if (pending_) {
		if (matches(frame.taken_with, pending_log_ev_)) {
			pending_ = false;
		} else if (frame.frame >= pending_frame_ &&
			   frame.frame - pending_frame_ <= kMaxInFlightFrames) {
			out = pending_out_;
			out.metric = s;
			return out;
		} else {
			pending_ = false;
			nm_.stop();
			mode_ = Mode::Start;
		}
	}
	/* Holding, but the camera is elsewhere (someone else moved it): start over. */
	if (mode_ == Mode::Hold && !matches(frame.taken_with, held_log_ev_))
		mode_ = Mode::Start;

	const double mean = frame.meter.weight > 0.0 ? frame.meter.mean : cv::mean(working_.luma)[0];

	if (global_.pending()) {
		/* The first frame: a wide sweep from here, no fallback first. */
		enter_sweep();
		global_.start(&sweep_, {x, s, working_.saturated_fraction, working_.dark_fraction},
			      std::log(allocator_.min_exposure_value_us()),
			      std::log(allocator_.max_exposure_value_us()));
		return sweep_step(frame, s);
	}

	if (mode_ != Mode::Search && mode_ != Mode::Sweep) {
		const double fb = std::log(fallback_step_);
		double step = 0.0;
		bool fallback = true;
		if (working_.saturated_fraction > saturated_share_)
			step = -fb;
		else if (working_.dark_fraction > dark_share_ || mean < kDarkMean ||
			 last_score_.gradient <= 0.0 ||
			 (mode_ == Mode::Start && start_band_ > 1.0 && mean > 0.0 &&
			  std::fabs(std::log(mean / fallback_target_)) > std::log(start_band_)))
		{
			/* ln(target/mean) over the slope of ln mean against ln EV seen
			 * between the last two fallback frames: clipping makes the mean
			 * grow slower than the exposure, which a plain ratio step would
			 * approach one small step per control delay. */
			double slope = 1.0;
			if (fallback_valid_ && mean > kBlackMean && fallback_mean_ > kBlackMean &&
			    std::fabs(x - fallback_x_) > 0.05)
				slope = std::clamp(std::log(mean / fallback_mean_) / (x - fallback_x_), 0.2, 1.0);
			step = mean <= kBlackMean ? fb
						  : std::clamp(std::log(fallback_target_ / mean) / slope, -fb, fb);
		} else
			fallback = false;
		fallback_valid_ = fallback;
		fallback_x_ = x;
		fallback_mean_ = mean;
		if (fallback) {
			nm_.stop();
			mode_ = Mode::Start;
			ControllerOutput o = request_ev(x + step, frame, ControllerState::Searching, s);
			if (std::fabs(pending_log_ev_ - x) <= match_tolerance_)
				o.state = ControllerState::Locked; /* pinned at a limit */
			pending_out_.state = o.state;
			return o;
		}
	}

	if (mode_ == Mode::Hold) {
		if (reference_frames_ < static_cast<int>(reinit_frames_)) {
			reference_sum_ += s;
			reference_mean_sum_ += mean;
			reference_frames_++;
			reference_ = reference_sum_ / reference_frames_;
			reference_mean_ = reference_mean_sum_ / reference_frames_;
			return request_ev(held_log_ev_, frame, ControllerState::Converged, s);
		}
		const double scale = std::max(std::fabs(reference_), 1e-9);
		const bool dropped = s < reference_ - reinit_drop_ * scale;
		const bool recovered = s >= reference_ - 0.5 * reinit_drop_ * scale;
		const double brightness = mean > 0.0 && reference_mean_ > 0.0
			? std::fabs(std::log(mean / reference_mean_)) : HUGE_VAL;
		const bool moved = reinit_brightness_ > 1.0 && brightness > std::log(reinit_brightness_);
		if (dropped || moved)
			below_frames_++;
		else if (recovered || brightness < 0.5 * std::log(reinit_brightness_))
			below_frames_ = 0;
		if (below_frames_ < static_cast<int>(reinit_frames_))
			return request_ev(held_log_ev_, frame, ControllerState::Converged, s);
		mode_ = Mode::Start; /* the scene changed: search again from here */
	}

	if (mode_ == Mode::Sweep)
		return sweep_step(frame, s);
	if (mode_ == Mode::Start && use_sweep_) {
		start_sweep(x, s);
		return sweep_step(frame, s);
	}
	if (mode_ == Mode::Search && refining_) {
		/* The sweep's estimate came back: Nelder-Mead from it, with a small step. */
		refining_ = false;
		NelderMeadOptions o;
		o.lower = {std::log(allocator_.min_exposure_value_us())};
		o.upper = {std::log(allocator_.max_exposure_value_us())};
		/* Near the estimate: no point farther than two steps from the best. */
		o.max_step = {2.0 * std::log(refine_step_)};
		nm_.start({x}, -s, {std::log(refine_step_)}, o);
	} else if (mode_ == Mode::Start) {
		start_search(x, s, mean);
	} else {
		nm_.tell(-s);
		if (nm_.converged(tolerance_) || nm_.evaluations() >= static_cast<int>(max_evaluations_)) {
			held_log_ev_ = nm_.best()[0];
			/* Not a vertex scoring below a probe the sweep already
			 * measured (a narrow peak the simplex started beside:
			 * MtTamWest from 100×, docs/benchmarks.md). */
			if (have_sweep_best_ &&
			    sweep_best_score_ > -nm_.best_value())
				held_log_ev_ = sweep_best_log_ev_;
			have_sweep_best_ = false;
			mode_ = Mode::Hold;
			reference_sum_ = reference_mean_sum_ = 0.0;
			reference_frames_ = 0;
			below_frames_ = 0;
			ControllerOutput o = request_ev(held_log_ev_, frame, ControllerState::Converged, s);
			held_log_ev_ = pending_log_ev_;
			return o;
		}
	}
	return request_ev(nm_.ask()[0], frame, ControllerState::Searching, s);
}

} /* namespace autoexposure */
