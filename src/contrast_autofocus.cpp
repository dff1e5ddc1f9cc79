/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/contrast_autofocus.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>


namespace autoexposure {

namespace {

/* Below this mean a frame is too dark to judge focus on. */
constexpr double kDarkMean = 1e-3;

} /* namespace */

ContrastAutofocus::ContrastAutofocus(std::unique_ptr<Controller> exposure)
	: inner_(std::move(exposure))
{
	name_ = std::string(inner_->name()) + "+contrast-af";
	/* The inner controller's tunables stay its own: the table points into it. */
	parameters_ = inner_->parameters();
	parameters_.add({"af-working-width", 0.0, 8192.0, 320.0,
			 "luma width the focus measure runs at after area downsampling (0: full size)"},
			&working_width_);
	parameters_.add({"af-initial-step", 0.001, 1.0, 0.125,
			 "step of the coarse pass over the focus range before the climb, fraction of "
			 "focus-max − focus-min"},
			&initial_step_);
	parameters_.add({"af-min-step", 0.0001, 1.0, 0.01,
			 "a climb ends when its step is below this fraction of the focus range"},
			&min_step_);
	parameters_.add({"af-match-tolerance", 1e-6, 0.5, 0.002,
			 "a frame counts as taken at the focus asked for within this fraction of the "
			 "focus range"},
			&match_tolerance_);
	parameters_.add({"af-refocus-drop", 0.0, 1.0, 0.3,
			 "held: a focus measure below (1 − this) × the held reference for "
			 "af-refocus-frames frames in a row starts a new climb"},
			&refocus_drop_);
	parameters_.add({"af-refocus-frames", 1.0, 1000.0, 3.0,
			 "held frames averaged into the reference, and frames a drop must last"},
			&refocus_frames_);
}

const char *ContrastAutofocus::name() const
{
	return name_.c_str();
}

void ContrastAutofocus::set_target(double target)
{
	inner_->set_target(target);
}

void ContrastAutofocus::set_response(const CameraResponse &response)
{
	inner_->set_response(response);
}

void ContrastAutofocus::configure(const ExposureLimits &limits, const ExposureSettings &start)
{
	inner_->configure(limits, start);
	limits_ = limits;
	mode_ = Mode::Start;
	pending_ = false;
	searches_ = 0;
	best_focus_ = limits.clamp(start).focus;
}

double ContrastAutofocus::focus_measure(const cv::Mat &luma01)
{
	if (luma01.empty() || luma01.type() != CV_32FC1)
		return 0.0;
	const double mean = cv::mean(luma01)[0];
	if (!(mean > kDarkMean))
		return 0.0;
	thread_local cv::Mat gx, gy; /* kept: fresh buffers per frame cost page faults */
	cv::Sobel(luma01, gx, CV_32F, 1, 0, 3);
	cv::Sobel(luma01, gy, CV_32F, 0, 1, 3);
	const double tenengrad = (gx.dot(gx) + gy.dot(gy)) / static_cast<double>(luma01.total());
	return tenengrad / (mean * mean);
}

void ContrastAutofocus::start_climb(double focus, double measure)
{
	best_focus_ = focus;
	best_measure_ = measure;
	coarse_index_ = 0;
	mode_ = Mode::Coarse;
	searches_++;
}

int ContrastAutofocus::coarse_positions() const
{
	return static_cast<int>(std::floor(1.0 / initial_step_ + 1e-9)) + 1;
}

double ContrastAutofocus::coarse_position(int index) const
{
	const double range = limits_.focus_max - limits_.focus_min;
	return std::min(limits_.focus_min + index * initial_step_ * range, limits_.focus_max);
}

ControllerOutput ContrastAutofocus::process(const FrameContext &frame)
{
	ControllerOutput out = inner_->process(frame);
	const double range = limits_.focus_max - limits_.focus_min;
	if (!(range > 0.0))
		return out; /* focus not driven */

	const ExposureSettings exposure = out.has_request ? out.request : frame.taken_with;
	auto answer = [&](double focus, ControllerState climbing) {
		ControllerOutput o = out;
		o.has_request = true;
		o.request = exposure;
		o.request.focus = std::clamp(focus, limits_.focus_min, limits_.focus_max);
		if (climbing == ControllerState::Searching)
			o.state = climbing;
		o.probe = false;
		return o;
	};

	if (!frame.image ||
	    !make_working_image(metric_region(frame), static_cast<int>(working_width_), &working_))
		return answer(pending_ ? requested_focus_ : best_focus_, out.state);
	const double measure = focus_measure(working_.luma);
	const double tol = match_tolerance_ * range;
	const double taken = frame.taken_with.focus;

	if (pending_) {
		if (std::fabs(taken - requested_focus_) <= tol) {
			pending_ = false;
		} else if (frame.frame >= pending_frame_ &&
			   frame.frame - pending_frame_ <= kMaxInFlightFrames) {
			return answer(requested_focus_,
				      mode_ == Mode::Climb || mode_ == Mode::Coarse
					      ? ControllerState::Searching : out.state);
		} else {
			pending_ = false;
			mode_ = Mode::Start;
		}
	}
	auto request = [&](double focus, ControllerState state) {
		requested_focus_ = std::clamp(focus, limits_.focus_min, limits_.focus_max);
		pending_ = std::fabs(requested_focus_ - taken) > tol;
		pending_frame_ = frame.frame;
		return answer(requested_focus_, state);
	};

	if (mode_ == Mode::Hold) {
		if (std::fabs(taken - best_focus_) > tol) {
			mode_ = Mode::Start; /* someone else moved the lens */
		} else if (reference_frames_ < static_cast<int>(refocus_frames_)) {
			reference_ = (reference_ * reference_frames_ + measure) / (reference_frames_ + 1);
			reference_frames_++;
			return request(best_focus_, out.state);
		} else {
			if (measure < (1.0 - refocus_drop_) * reference_)
				below_frames_++;
			else
				below_frames_ = 0;
			if (below_frames_ < static_cast<int>(refocus_frames_))
				return request(best_focus_, out.state);
			mode_ = Mode::Start; /* the scene moved out of focus */
		}
	}
	if (mode_ == Mode::Start) {
		/* As a camera's AF waits for its AE: frames of a moving exposure
		 * differ in noise more than in focus (the measure is relative). */
		if (out.state == ControllerState::Searching || out.state == ControllerState::Probing)
			return request(taken, out.state);
		start_climb(taken, measure);
		return request(coarse_position(0), ControllerState::Searching);
	}

	if (mode_ == Mode::Coarse) {
		/* This frame answers coarse position coarse_index_. */
		if (measure > best_measure_) {
			best_focus_ = taken;
			best_measure_ = measure;
		}
		if (++coarse_index_ < coarse_positions())
			return request(coarse_position(coarse_index_), ControllerState::Searching);
		/* The fine climb from the best coarse position, half a coarse step up first. */
		mode_ = Mode::Climb;
		step_ = initial_step_ * range / 2.0;
		double first = best_focus_ + step_;
		if (first > limits_.focus_max) {
			step_ = -step_;
			first = best_focus_ + step_;
		}
		return request(first, ControllerState::Searching);
	}

	/* Climbing: this frame answers the last step. */
	if (measure > best_measure_) {
		best_focus_ = taken;
		best_measure_ = measure;
	} else {
		step_ = -step_ / 2.0;
	}
	double next = best_focus_ + step_;
	if (next > limits_.focus_max || next < limits_.focus_min) {
		/* At a limit: the other way, finer. */
		step_ = -step_ / 2.0;
		next = best_focus_ + step_;
	}
	if (std::fabs(step_) < min_step_ * range) {
		mode_ = Mode::Hold;
		reference_ = 0.0;
		reference_frames_ = 0;
		below_frames_ = 0;
		return request(best_focus_, out.state);
	}
	return request(next, ControllerState::Searching);
}

std::unique_ptr<Controller> with_contrast_autofocus(std::unique_ptr<Controller> exposure)
{
	if (!exposure)
		return nullptr;
	return std::make_unique<ContrastAutofocus>(std::move(exposure));
}

} /* namespace autoexposure */
