/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/exposure_loop.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace autoexposure {

namespace {

constexpr int kAgreeing = 2; /* measurements in a row that make a delay */
/* A step that cannot show (into black or clipping) is assumed there after
 * this many frames while no delay is measured (at least the configured
 * one): as long as the longest delay of a camera we know of, so that the
 * next request is not made before it has landed. */
constexpr unsigned kUnshownGuess = 4;
constexpr double kClearStep = 0.3;   /* ln EV: a step that measures the delay alone … */
constexpr double kClearMargin = 2.0; /* … when it moves this much more than a step must */
constexpr double kCheckedStep = 0.3; /* ln EV: steps a frame is checked against */
constexpr int kMisses = 2;           /* of the last kChecks steps not seen: wrong delay */
constexpr int kChecks = 6;
/* Frames past the reported delay before an unseen request is written again,
 * and how often: a camera that rounds a value never shows it exactly. */
constexpr std::uint64_t kRewriteMargin = 2;
constexpr unsigned kRewrites = 3;
constexpr int kAgreeingSuspect = 3;  /* after steps were missed: measurements that make a delay */
constexpr unsigned kLateFrames = 2;  /* frames a step may show late before it is taken as there */

double log_ev(const ExposureSettings &s)
{
	return std::log(exposure_value_us(s));
}

bool same_setting(const ExposureSettings &a, const ExposureSettings &b)
{
	return std::fabs(log_ev(a) - log_ev(b)) < 1e-6 && a.focus == b.focus;
}

/* A step of @p step_log_ev from a frame @p before that was clipped (down)
 * or black (up): out of it the frame must change, unless the write is late. */
bool out_of_clipping_or_black(const FrameBrightness &before, double step_log_ev)
{
	return std::isfinite(step_log_ev) && (step_log_ev < 0.0 ? before.clipped : before.black);
}

} /* namespace */

const char *delay_source_name(DelaySource source)
{
	switch (source) {
	case DelaySource::Meta:
		return "meta";
	case DelaySource::Configured:
		return "configured";
	case DelaySource::Measured:
		return "measured";
	}
	return "measured";
}

ExposureLimits limits_in_force(const ExposureLimits &user, const ExposureLimits *camera,
			       double frame_period_us, std::string *warning)
{
	ExposureLimits l = user;
	if (camera) {
		const ExposureLimits both = l.intersect(*camera);
		std::string why;
		if (both.valid(&why)) {
			l = both;
		} else {
			if (warning)
				*warning = "The exposure limits do not overlap the camera's range (" + why +
					   "); using the camera's.";
			l = *camera;
		}
	}
	if (frame_period_us > 0.0 && frame_period_us >= l.exposure_min_us)
		l.exposure_max_us = std::fmin(l.exposure_max_us, frame_period_us);
	return l;
}

ExposureLoop::ExposureLoop(unsigned control_delay_frames)
{
	set_control_delay(control_delay_frames);
}

void ExposureLoop::set_control_delay(unsigned frames)
{
	/* A configured delay is checked like a measured one: the first step
	 * that shows where it says confirms it. */
	configured_ = std::min(frames, kMaxConfigured);
	remeasure();
}

DelaySource ExposureLoop::delay_source() const
{
	if (reported_)
		return DelaySource::Meta;
	return configured_ && control_delay() == configured_ ? DelaySource::Configured
							     : DelaySource::Measured;
}

unsigned ExposureLoop::control_delay() const
{
	if (reported_)
		return meta_delay_;
	if (!waiting_)
		return history_.control_delay();
	return measured_ ? measured_ : configured_;
}

ExposureSettings ExposureLoop::start(const ExposureSettings &start, bool camera_is_there)
{
	const ExposureSettings s = limits_.clamp(start);
	started_ = true;
	last_output_ = ControllerOutput();
	history_.reset(s);
	landed_ = s;
	pending_ = false;
	last_request_ = s;
	sent_.fill(Sent());
	if (!camera_is_there) {
		/* The camera is somewhere else until a frame shows the start; the
		 * frame about to be processed was taken before it was written. */
		pending_ = waiting_;
		pending_settings_ = s;
		pending_after_ = frame_;
		pending_before_ = FrameBrightness();
		landed_step_unknown_ = true;
		remember_sent(s, frame_);
	}
	if (controller_)
		controller_->configure(limits_, s);
	return s;
}

void ExposureLoop::reconfigure(const ExposureSettings &at)
{
	if (controller_)
		controller_->configure(limits_, limits_.clamp(at));
}

void ExposureLoop::command(const ExposureSettings &settings)
{
	if (frame_ == 0) {
		history_.reset(settings);
		landed_ = settings;
		pending_ = false;
		return;
	}
	request(frame_ - 1, settings, previous_);
}

void ExposureLoop::request(std::uint64_t after_frame, const ExposureSettings &settings,
			   const FrameBrightness &now)
{
	history_.push(after_frame, settings);
	if (waiting_ && !same_setting(settings, pending_ ? pending_settings_ : landed_)) {
		pending_ = true;
		pending_settings_ = settings;
		pending_after_ = after_frame;
		pending_before_ = now;
		landed_step_unknown_ = false;
	}
	if (!same_setting(settings, last_request_)) {
		last_request_ = settings;
		remember_sent(settings, after_frame);
	}
}

void ExposureLoop::remember_sent(const ExposureSettings &settings, std::uint64_t after_frame)
{
	sent_[next_sent_] = Sent{settings, after_frame, false, 0};
	next_sent_ = (next_sent_ + 1) % sent_.size();
}

bool ExposureLoop::rewrite_due(std::uint64_t n)
{
	Sent &e = sent_[(next_sent_ + sent_.size() - 1) % sent_.size()];
	const std::uint64_t wait = (meta_delay_ ? meta_delay_ : kMaxMeasured) + kRewriteMargin;
	if (e.seen || e.rewrites >= kRewrites || n < e.after + wait)
		return false;
	e.rewrites++;
	e.after = n;
	return true;
}

bool ExposureLoop::misses_steps(std::uint64_t n, const FrameBrightness &b)
{
	/* The frame where the delay in use says a step lands must show it. */
	if (n == 0)
		return false;
	const double step = log_ev(history_.in_effect(n)) - log_ev(history_.in_effect(n - 1));
	if (std::fabs(step) < kCheckedStep)
		return false;
	const StepResponse r = step_response(previous_, b, step, noise_log_mean_);
	if (r == StepResponse::Undecided)
		return false;
	checks_ = (checks_ << 1 | (r == StepResponse::NotYet ? 1u : 0u)) & ((1u << kChecks) - 1u);
	int missed = 0;
	for (unsigned c = checks_; c; c >>= 1)
		missed += static_cast<int>(c & 1u);
	if (missed < kMisses)
		return false;
	checks_ = 0;
	return true;
}

void ExposureLoop::remeasure()
{
	const std::uint64_t n = frame_;
	const ExposureSettings believed = n > 0 ? history_.in_effect(n - 1) : landed_;
	waiting_ = true;
	agreeing_ = 0;
	disagreed_ = false;
	checks_ = 0;
	landed_ = believed;
	/* Requests made under the old delay may still be in flight, each
	 * landing on a frame of its own: no frame tells which. Wait until the
	 * newest has surely landed, and measure nothing meanwhile. */
	pending_ = false;
	quiet_until_ = started_ && n > 0 ? n + kMaxMeasured : 0;
	estimator_.reset();
	cycles_.reset();
}

ExposureSettings ExposureLoop::pair(std::uint64_t n, const FrameBrightness &b, bool *settled)
{
	if (!waiting_) {
		/* The delay says which request is in effect; the frame must
		 * agree. A step it does not show has landed late: the frame is not
		 * judged, for up to kLateFrames frames. */
		const ExposureSettings predicted = history_.in_effect(n);
		const double step = log_ev(predicted) - log_ev(landed_);
		*settled = true;
		const StepResponse r = n > 0 && std::fabs(step) >= kCheckedStep
					       ? step_response(previous_, b, step, noise_log_mean_)
					       : StepResponse::Shows;
		/* Into clipping or black nothing shows: once writes were seen to
		 * land late, it is taken as there a frame later (when a late write
		 * has landed too). A step out of clipping or black that left the
		 * frame as it was is held a frame even before: judged at once, a
		 * write that landed late would pass a frame at the old setting for
		 * one at the new. */
		if (r == StepResponse::Undecided && (late_seen_ || out_of_clipping_or_black(previous_, step)) &&
		    ++late_frames_ < kLateFrames) {
			*settled = false;
			return landed_;
		}
		if (r == StepResponse::NotYet) {
			if (++late_frames_ <= kLateFrames) {
				*settled = false;
				return landed_;
			}
			/* Not seen in time: lost, or a response too weak to tell. The
			 * frames go on being judged by the delay. */
			late_frames_ = 0;
			return predicted;
		}
		/* A step that showed a frame after it was due: this camera's
		 * writes land late now and then. */
		if (r == StepResponse::Shows && late_frames_ > 0)
			late_seen_ = true;
		late_frames_ = 0;
		return predicted;
	}
	if (n < quiet_until_) {
		*settled = false;
		return landed_;
	}
	if (quiet_until_ != 0 && n == quiet_until_) {
		landed_ = last_request_;
		quiet_until_ = 0;
	}
	if (pending_ && n <= pending_after_) {
		/* Taken before the request was written. */
		pending_before_ = b;
		*settled = false;
		return landed_;
	}
	if (pending_) {
		const unsigned waited = static_cast<unsigned>(n - pending_after_);
		const double step = landed_step_unknown_
					    ? std::numeric_limits<double>::quiet_NaN()
					    : log_ev(pending_settings_) - log_ev(landed_);
		const StepResponse r = step_response(pending_before_, b, step, noise_log_mean_);
		const unsigned timeout = std::max(kMaxMeasured, configured_);
		const unsigned guess = measured_ ? measured_ : std::max(configured_, kUnshownGuess);
		bool lands = false;
		if (r == StepResponse::Shows) {
			lands = true;
			/* Once steps were missed, measurements that disagree mean a
			 * delay that varies (writes landing a frame late now and
			 * then): no delay pairs such a camera's frames, so every
			 * request waits to be seen from then on. */
			if (suspect_ && measured_ != 0 && waited != measured_)
				varying_ = true;
			if (measured_ != 0 && (waited == measured_ + 1 || waited + 1 == measured_))
				late_seen_ = true;
			if (measured_ != 0 && waited != measured_)
				disagreed_ = true;
			agreeing_ = waited == measured_ ? agreeing_ + 1 : 1;
			measured_ = waited;
			/* One step is enough when it is the configured delay, or clear:
			 * a large step, seen well above what a step must move; not once
			 * two measurements differed (a write landing late measures one
			 * frame more, which may be the configured delay). */
			const double moved = (step > 0.0 ? 1.0 : -1.0) *
					     (b.log_mean - pending_before_.log_mean);
			const bool clear = std::fabs(step) >= kClearStep &&
					   moved >= kClearMargin * step_needed(step, noise_log_mean_);
			const bool enough = suspect_ ? agreeing_ >= kAgreeingSuspect
						     : agreeing_ >= kAgreeing ||
							       (!disagreed_ && (measured_ == configured_ || clear));
			if (measured_ <= kMaxMeasured && !varying_ && enough) {
				waiting_ = false;
				history_.set_control_delay(measured_);
			}
		} else {
			/* A step out of clipping (black) that left the frame as it was
			 * may be a write landing late: a frame longer before it is
			 * taken as there. */
			const unsigned unseen = guess + (out_of_clipping_or_black(pending_before_, step) ? 1u : 0u);
			/* Nothing can show it (or nothing did in time): assume it is there. */
			lands = waited >= (r == StepResponse::Undecided ? unseen : timeout);
		}
		if (lands) {
			landed_ = pending_settings_;
			pending_ = false;
		}
	}
	*settled = !pending_;
	return landed_;
}

LoopStep ExposureLoop::process(const LoopInput &input)
{
	LoopStep step;
	const std::uint64_t n = frame_;
	step.frame = n;
	const bool metered = input.image && input.image->valid() && input.metering;
	if (metered)
		step.meter = meter(*input.image, *input.metering);
	const FrameBrightness b = metered ? FrameBrightness::of(step.meter) : FrameBrightness();

	bool settled = true;
	bool unchanged = false; /* taken with the same setting as the frame before */
	if (input.reported) {
		step.taken_with = *input.reported;
		reported_ = true;
		/* The newest request the frame shows, seen for the first time. */
		for (std::size_t k = 1; k <= sent_.size(); k++) {
			Sent &e = sent_[(next_sent_ + sent_.size() - k) % sent_.size()];
			if (!e.seen && e.after < n && same_setting(step.taken_with, e.settings)) {
				meta_delay_ = static_cast<unsigned>(n - e.after);
				for (Sent &older : sent_)
					if (older.after <= e.after)
						older.seen = true;
				break;
			}
		}
		landed_ = step.taken_with;
	} else {
		reported_ = false;
		const ExposureSettings before = landed_;
		const bool was_pending = pending_;
		step.taken_with = pair(n, b, &settled);
		unchanged = waiting_ ? !was_pending && settled && same_setting(before, step.taken_with)
				     : n > 0 && same_setting(history_.in_effect(n - 1), step.taken_with);
		if (!waiting_)
			landed_ = step.taken_with;
	}

	if (!input.reported && metered) {
		if (unchanged && previous_.valid && b.valid)
			noise_log_mean_ = std::clamp(0.9 * noise_log_mean_ +
							     0.1 * std::fabs(b.log_mean - previous_.log_mean),
						     0.002, 0.2);
		estimator_.observe(n, b);
		if (!waiting_ && (estimator_.better_lag(control_delay()) != 0 || misses_steps(n, b))) {
			suspect_ = true;
			remeasure();
		}
		if (cycles_.observe(b)) {
			if (!warned_cycle_) {
				step.warning = "The exposure swings between two levels frame after frame "
					       "(a limit cycle) with a control delay of " +
					       std::to_string(control_delay()) + " frames (" +
					       delay_source_name(delay_source()) +
					       "): waiting for each setting to show in the frames before the "
					       "next, and measuring the delay again.";
				warned_cycle_ = true;
			}
			remeasure();
		}
	}

	ControllerOutput out;
	if (!started_ || !controller_ || !metered) {
		out.metric = step.meter.mean;
		out.state = ControllerState::Locked;
	} else if (!settled) {
		out = last_output_;
		out.has_request = false;
		out.probe = false;
	} else {
		FrameContext ctx;
		ctx.frame = n;
		ctx.image = input.image;
		ctx.taken_with = step.taken_with;
		ctx.metering = input.metering;
		ctx.meter = step.meter;
		ctx.targets = input.targets;
		try {
			out = controller_->process(ctx);
			step.ran = true;
		} catch (const std::exception &e) {
			step.warning = std::string("Controller failed: ") + e.what();
			out = ControllerOutput();
		}
		last_output_ = out;
	}
	if (out.has_request) {
		out.request = limits_.clamp(out.request);
		request(n, out.request, b);
	}
	/* Only a frame's own record can tell that a write was lost. */
	if (input.reported && started_ && rewrite_due(n)) {
		out.has_request = true;
		out.request = last_request_;
		step.rewrite = true;
	}
	estimator_.record_request(n, log_ev(last_request_));

	step.output = out;
	step.control_delay = control_delay();
	step.delay_source = delay_source();
	previous_ = b;
	frame_++;
	return step;
}

} /* namespace autoexposure */
