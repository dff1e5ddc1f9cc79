/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/gamma_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core.hpp>

namespace autoexposure {

namespace {

constexpr std::size_t kMaxSamples = 16;
constexpr int kMaxTerms = 6; /* 5th order */
/* Dense grid over the scaled range, then a golden-section refinement. */
constexpr int kDenseSteps = 180;
constexpr int kRefineIterations = 40;
/* A fitted peak further than this share of the sample range from the best
 * sample (above: ringing, below: a fit that misses the peak) is not trusted. */
constexpr double kMaxPeakError = 0.25;
/* Means below this are black: step up by the cap. */
constexpr double kBlackMean = 1e-6;
constexpr double kFallbackMean = 0.5;
/* |ln| exposure-value difference up to which a frame counts as taken with a request. */
constexpr double kMatchTolerance = 0.01;
/* Held frames averaged into the reference, and frames a drop must last. */
constexpr int kReferenceFrames = 3;
/* The search's reference intensity stays where μ^(γ̂−1) is a sane ratio. */
constexpr double kMinSearchMean = 0.02;
constexpr double kMaxSearchMean = 0.98;

/* Σ c_k t^k (Horner). */
double poly(const double *c, int terms, double t)
{
	double v = 0.0;
	for (int k = terms - 1; k >= 0; k--)
		v = v * t + c[k];
	return v;
}

double poly_second_derivative(const double *c, int terms, double t)
{
	double v = 0.0;
	for (int k = terms - 1; k >= 2; k--)
		v = v * t + k * (k - 1) * c[k];
	return v;
}

/*
 * Least squares min ‖A c − y‖ for the n × k row-major @p a (n ≥ k) by
 * Householder QR, in place: @p a and @p y are overwritten. No normal
 * equations, no allocation. False when a column is (numerically) dependent.
 */
bool solve_least_squares_qr(double *a, double *y, int n, int k, double *c)
{
	double diagonal[kMaxTerms];
	for (int j = 0; j < k; j++) {
		double norm = 0.0;
		for (int i = j; i < n; i++)
			norm += a[i * k + j] * a[i * k + j];
		norm = std::sqrt(norm);
		if (norm < 1e-12)
			return false;
		/* v = column j (rows j..n−1) − α e_j, with α of the opposite sign
		 * to avoid cancellation; H = I − 2 v vᵀ / vᵀv maps it to α e_j. */
		const double alpha = a[j * k + j] > 0.0 ? -norm : norm;
		a[j * k + j] -= alpha;
		double v_norm2 = 0.0;
		for (int i = j; i < n; i++)
			v_norm2 += a[i * k + j] * a[i * k + j];
		for (int col = j + 1; col <= k; col++) { /* col == k: the right-hand side */
			double dot = 0.0;
			for (int i = j; i < n; i++)
				dot += a[i * k + j] * (col < k ? a[i * k + col] : y[i]);
			const double f = 2.0 * dot / v_norm2;
			for (int i = j; i < n; i++) {
				double &x = col < k ? a[i * k + col] : y[i];
				x -= f * a[i * k + j];
			}
		}
		diagonal[j] = alpha;
	}
	for (int j = k - 1; j >= 0; j--) {
		double v = y[j];
		for (int l = j + 1; l < k; l++)
			v -= a[j * k + l] * c[l];
		c[j] = v / diagonal[j];
	}
	return true;
}

} /* namespace */

const std::vector<double> &GammaController::anchors()
{
	static const std::vector<double> kAnchors = {0.1, 0.5, 0.8, 1.0, 1.2, 1.5, 1.9};
	return kAnchors;
}

GammaController::GammaController(Update update) : update_(update)
{
	const bool linear = update == Update::Linear;
	parameters_.add({"delta", 0.0, 0.99, 0.06,
			 "activation threshold δ on the Sobel magnitude normalised by 4√2"},
			&delta_);
	parameters_.add({"lambda", 1.0, 1.0e6, 1000.0,
			 "steepness λ of the log mapping of gradient magnitude to information"},
			&lambda_);
	parameters_.add({"kp", 0.01, 2.0, linear ? 0.2 : 0.1,
			 "proportional gain K_p of the exposure update"},
			&kp_);
	if (!linear)
		parameters_.add({"d", 0.01, 10.0, 0.5,
				 "shape d of the non-linear update: smaller is flatter near γ̂ = 1"},
				&d_);
	parameters_.add({"working-width", 0.0, 8192.0, 320.0,
			 "largest luma width the metric runs at, after area downsampling by a whole "
			 "factor (0: full size)"},
			&working_width_);
	parameters_.add({"max-step", 1.01, 64.0, 4.0,
			 "largest change of exposure value per frame, as a ratio"},
			&max_step_);
	parameters_.add({"converged-band", 0.0, 0.9, 0.05,
			 "|γ̂ − 1| up to which the exposure is held and counts as converged"},
			&converged_band_);
	parameters_.add({"min-information", 0.0, 1.0, 1e-3,
			 "gradient information per pixel (at γ = 1) below which a brightness step "
			 "towards mid-grey replaces the γ search"},
			&min_information_);
	parameters_.add_switch("fast-start", true,
			"on: at start and after a fallback, search: step by the ratio γ̂ stands for at "
			"the frame's mean, μ^(γ̂−1), if larger than the update, bisecting the bracket "
			"of exposures seen too dark and too bright, until it is narrow or γ̂ converges",
			&fast_start_);
	parameters_.add_switch("refine", true,
			"on: once γ̂ converges, sweep the real exposure around it (refine-ratio, one "
			"probe per frame), hold the parabola's vertex through the best measured M at "
			"γ = 1 and its neighbours, and return to γ when the held M drops by "
			"refine-drop; off: hold where γ̂ converged (the papers)",
			&refine_);
	parameters_.add({"refine-ratio", 1.05, 16.0, 1.12,
			 "exposure-value ratio between neighbouring probes of the refinement sweep"},
			&refine_ratio_);
	parameters_.add({"refine-probes", 1.0, 32.0, 8.0,
			 "probes per side of the refinement sweep at most"},
			&refine_probes_);
	parameters_.add_switch("refine-down", false,
			"on: the refinement sweep probes both sides of γ̂'s fixed point; off: brighter "
			"exposures only (γ-mapping cannot bring back shadow detail that quantisation "
			"erased, so the fixed point tends to lie below M's maximum)",
			&refine_down_);
	parameters_.add_switch("refine-predict", true,
			"on: a side of the refinement sweep also stops once the parabola through its "
			"last three probes puts M's peak within the probes already asked for (those in "
			"flight reach it; further ones would measure its fall); off: only at a fall",
			&refine_predict_);
	parameters_.add({"refine-drop", 0.0, 1.0, 0.2,
			 "held after the refinement: M below (1 − refine-drop) × the held reference for "
			 "3 frames in a row returns to the γ update"},
			&refine_drop_);
	parameters_.add({"saturated-share", 0.0, 1.0, 0.5,
			 "share of clipped samples above which the frame steps down by max-step"},
			&saturated_share_);
	parameters_.add({"dark-share", 0.0, 1.0, 0.5,
			 "share of black samples above which a frame whose γ̂ < 1 steps up by max-step"},
			&dark_share_);

	GlobalSweep::Options global;
	global.description =
		"on: the first frame starts a pipelined sweep of measured M (γ = 1) instead of "
		"the γ search: one new exposure value per frame, global-ratio apart, a side "
		"stopping after global-falls falls in a row or at a probe clipped beyond "
		"global-saturated-share (black beyond dark-share), then a sweep of "
		"global-fine-ratio around its best probe whose estimate is held as after the "
		"refinement (not in the papers)";
	global.dark_share = &dark_share_;
	global.drop_default = 0.6;
	global_.add_parameters(&parameters_, global);

	const std::vector<double> &g = anchors();
	unit_anchor_ = static_cast<std::size_t>(std::find(g.begin(), g.end(), 1.0) - g.begin());
}

const char *GammaController::name() const
{
	return update_ == Update::Linear ? "gamma-linear" : "gamma-nonlinear";
}

void GammaController::configure(const ExposureLimits &limits, const ExposureSettings &start)
{
	(void)start;
	allocator_ = ExposureAllocator(limits);
	last_gamma_ = 1.0;
	decisions_.reset();
	search_.start(fast_start_);
	mode_ = Mode::Gamma;
	global_.reset();
}

void GammaController::start_global_sweep(const GlobalSweep::Frame &start)
{
	global_.start(&sweep_, start, std::log(allocator_.min_exposure_value_us()),
		      std::log(allocator_.max_exposure_value_us()));
	mode_ = Mode::Sweep;
	search_.stop();
}

ControllerOutput GammaController::refine_step(const FrameContext &frame, double metric)
{
	ControllerOutput out;
	out.metric = metric;
	const double x = std::log(exposure_value_us(frame.taken_with));
	const bool matches = std::fabs(x - request_log_ev_) <= kMatchTolerance;
	auto request = [&](double log_ev, ControllerState state) {
		out.state = state;
		request_exposure_value(allocator_, frame.taken_with, std::exp(log_ev), &out);
		request_log_ev_ = std::log(exposure_value_us(out.request));
		return out;
	};
	if (mode_ == Mode::Sweep) {
		/* The global sweep's rules apply while it runs; the refinement's
		 * sweep only scores its probes. */
		global_.observe(&sweep_, global_frame(x, metric), kMatchTolerance);
		if (!sweep_.done())
			return request(sweep_.next(), ControllerState::Searching);
		mode_ = Mode::Settle;
		request_frame_ = frame.frame;
		return request(sweep_.estimate(), ControllerState::Searching);
	}
	if (mode_ == Mode::Settle) {
		if (!matches) {
			if (frame.frame - request_frame_ <= kMaxInFlightFrames)
				return request(request_log_ev_, ControllerState::Searching);
			mode_ = Mode::Gamma; /* never taken as asked: back to γ */
			return request(x, ControllerState::Searching);
		}
		mode_ = Mode::Held;
		reference_sum_ = 0.0;
		reference_frames_ = 0;
		below_frames_ = 0;
	}
	/* Held: the reference is what the held setting measures; a lasting drop
	 * (or the camera elsewhere) hands back to the γ update. */
	if (!matches) {
		mode_ = Mode::Gamma;
		return out;
	}
	if (reference_frames_ < kReferenceFrames) {
		reference_sum_ += metric;
		reference_frames_++;
	} else if (metric < (1.0 - refine_drop_) * reference_sum_ / reference_frames_) {
		below_frames_++;
	} else {
		below_frames_ = 0;
	}
	if (below_frames_ >= kReferenceFrames) {
		mode_ = Mode::Gamma;
		search_.start(fast_start_);
	}
	return request(request_log_ev_, ControllerState::Converged);
}

GlobalSweep::Frame GammaController::global_frame(double log_ev, double metric) const
{
	return {log_ev, metric, working_.saturated_fraction, working_.dark_fraction};
}

double GammaController::frame_mean(const FrameContext &frame) const
{
	return frame.meter.weight > 0.0 ? frame.meter.mean : cv::mean(working_.luma)[0];
}

double GammaController::best_gamma(const std::vector<double> &gammas,
				   const std::vector<double> &metric)
{
	const std::size_t n = std::min({gammas.size(), metric.size(), kMaxSamples});
	if (n == 0)
		return 1.0;
	const std::size_t best = static_cast<std::size_t>(
		std::max_element(metric.begin(), metric.begin() + n) - metric.begin());
	const double hi = metric[best];
	const double lo = *std::min_element(metric.begin(), metric.begin() + n);
	if (!(hi - lo > 1e-12 * std::max(1.0, std::fabs(hi))))
		return 1.0; /* flat (or not finite): no direction to go */
	if (n < 3)
		return gammas[best];

	/* Least squares on t = (2γ − a − b)/(b − a) ∈ [−1, 1] with M scaled to
	 * [0, 1]: a Vandermonde matrix there is well conditioned for QR. */
	const double a = gammas[0], b = gammas[n - 1];
	const int terms = std::min<int>(kMaxTerms, static_cast<int>(n));
	double a_buf[kMaxSamples * kMaxTerms], y_buf[kMaxSamples], c_buf[kMaxTerms];
	for (std::size_t i = 0; i < n; i++) {
		const double t = (2.0 * gammas[i] - a - b) / (b - a);
		double p = 1.0;
		for (int k = 0; k < terms; k++, p *= t)
			a_buf[i * terms + k] = p;
		y_buf[i] = (metric[i] - lo) / (hi - lo);
	}
	if (!solve_least_squares_qr(a_buf, y_buf, static_cast<int>(n), terms, c_buf))
		return gammas[best];

	/* The maximum on [−1, 1]: dense grid, then golden section around it. */
	int best_i = 0;
	double best_v = -HUGE_VAL;
	for (int i = 0; i <= kDenseSteps; i++) {
		const double v = poly(c_buf, terms, -1.0 + 2.0 * i / kDenseSteps);
		if (v > best_v) {
			best_v = v;
			best_i = i;
		}
	}
	const double h = 2.0 / kDenseSteps;
	double l = std::max(-1.0, -1.0 + (best_i - 1) * h);
	double r = std::min(1.0, -1.0 + (best_i + 1) * h);
	const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
	for (int it = 0; it < kRefineIterations; it++) {
		const double m1 = r - phi * (r - l), m2 = l + phi * (r - l);
		if (poly(c_buf, terms, m1) >= poly(c_buf, terms, m2))
			r = m2;
		else
			l = m1;
	}
	double t_fit = 0.5 * (l + r);
	if (poly(c_buf, terms, t_fit) < best_v)
		t_fit = -1.0 + best_i * h;
	const double peak = poly(c_buf, terms, t_fit);
	const double gamma_fit = a + 0.5 * (t_fit + 1.0) * (b - a);

	/* Trust the fit only where the samples agree with it: its peak between
	 * the best sample's neighbours, close to its value, and the fit concave
	 * from the best sample to its peak. */
	const double left = gammas[best == 0 ? 0 : best - 1];
	const double right = gammas[std::min(best + 1, n - 1)];
	if (gamma_fit < left || gamma_fit > right || std::fabs(peak - 1.0) > kMaxPeakError)
		return gammas[best];
	const double t_best = (2.0 * gammas[best] - a - b) / (b - a);
	for (double s : {0.0, 0.5, 1.0}) {
		const double t = t_best + s * (t_fit - t_best);
		if (poly_second_derivative(c_buf, terms, t) > 1e-9)
			return gammas[best];
	}
	return gamma_fit;
}

double GammaController::update_factor(double gamma_hat) const
{
	/* Beyond [0, 2] the non-linear update's tangent runs off to infinity. */
	const double g = std::clamp(gamma_hat, 0.0, 2.0);
	const double alpha = g >= 1.0 ? 0.5 : 1.0;
	double error; /* 1 − γ̂ (linear) or R − 1 (non-linear), positive: brighten */
	if (update_ == Update::Linear) {
		error = 1.0 - g;
	} else {
		const double w = std::atan(1.0 / d_);
		error = d_ * std::tan((2.0 - g) * w - w);
	}
	return 1.0 + alpha * kp_ * error;
}

ControllerOutput GammaController::process(const FrameContext &frame)
{
	ControllerOutput out;
	const ImageView region = metric_region(frame);
	if (!frame.image ||
	    !make_working_image(region, static_cast<int>(working_width_), &working_))
		return out; /* nothing to measure: leave the camera alone */

	metric_params_.delta = delta_;
	metric_params_.lambda = lambda_;
	const double ev_us = exposure_value_us(frame.taken_with);

	if (global_.pending() && ev_us > 0.0)
		start_global_sweep(global_frame(std::log(ev_us),
						gradient_information(working_.luma, metric_params_)));
	if (mode_ != Mode::Gamma) {
		ControllerOutput r = refine_step(frame, gradient_information(working_.luma, metric_params_));
		if (mode_ != Mode::Gamma)
			return r;
		decisions_.reset();
	}

	/* A frame taken with the same setting as the last one that moved the
	 * exposure is still in flight: repeat that decision, so that noise
	 * cannot split the frames of a control delay into chains that each
	 * settle somewhere else. */
	if (const ControllerOutput *repeated = decisions_.repeat(ev_us, frame.frame)) {
		out = *repeated;
		out.metric = gradient_information(working_.luma, metric_params_);
		return out;
	}

	gradient_information_gamma(working_.luma, anchors(), metric_params_, &information_);
	const std::vector<double> &information = information_;
	out.metric = information[unit_anchor_];

	const double max_log_step = std::log(max_step_);
	/* log_step > 0 brightens; fallback: no γ̂ (or not trusted) on this frame. */
	double log_step = 0.0;
	bool fallback = true;
	out.state = ControllerState::Searching;
	if (working_.saturated_fraction > saturated_share_) {
		/* γ cannot darken detail that is already clipped, so its answer
		 * on a mostly clipped frame is unreliable: step down. */
		log_step = -max_log_step;
	} else if (out.metric < min_information_) {
		/* Black, white or flat: no gradient to compare, aim at mid-grey. */
		const double mean = frame_mean(frame);
		log_step = mean <= kBlackMean ? max_log_step : std::log(kFallbackMean / mean);
	} else {
		const double gamma_hat = best_gamma(anchors(), information);
		last_gamma_ = gamma_hat;
		if (working_.dark_fraction > dark_share_ && gamma_hat < 1.0) {
			log_step = max_log_step;
		} else if (std::fabs(gamma_hat - 1.0) <= converged_band_) {
			out.state = ControllerState::Converged;
			search_.stop();
			fallback = false;
			if (refine_) {
				/* γ-mapping cannot see what real exposure would clip, so its
				 * fixed point need not be M's maximum: measure around it. */
				mode_ = Mode::Sweep;
				sweep_.set_drop(0.0);
				sweep_.start(std::log(ev_us), out.metric, refine_ratio_,
					     static_cast<int>(refine_probes_),
					     refine_down_
						     ? std::log(allocator_.min_exposure_value_us())
						     : std::log(ev_us),
					     std::log(allocator_.max_exposure_value_us()), 1,
					     refine_predict_);
				return refine_step(frame, out.metric);
			}
		} else {
			fallback = false;
			log_step = std::log(update_factor(gamma_hat));
			if (search_.active()) {
				/* γ̂ simulates an exposure change: I^γ̂ = I · I^(γ̂−1), so
				 * at the frame's mean it stands for the ratio μ^(γ̂−1). */
				const double mean =
					std::clamp(frame_mean(frame), kMinSearchMean, kMaxSearchMean);
				const double equivalent = (gamma_hat - 1.0) * std::log(mean);
				if (std::fabs(equivalent) > std::fabs(log_step))
					log_step = equivalent;
			}
		}
	}
	/* A fallback while tracking: the scene changed, search again. */
	if (fallback && !search_.active())
		search_.start(fast_start_);
	log_step = std::clamp(log_step, -max_log_step, max_log_step);
	if (search_.active() && log_step != 0.0)
		log_step = search_.step(ev_us, log_step > 0.0 ? 1.0 : -1.0, log_step, max_log_step);

	/* Based on what this frame was taken with, like the mean controller:
	 * frames still in flight repeat the request rather than compound it. */
	request_exposure_value(allocator_, frame.taken_with, ev_us * std::exp(log_step), &out);
	decisions_.record(out, ev_us, frame.frame);
	return out;
}

} /* namespace autoexposure */
