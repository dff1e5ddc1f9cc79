/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/detection_focus_controller.h"

#include <algorithm>
#include <cmath>

namespace autoexposure {

DetectionFocusController::DetectionFocusController()
{
	parameters_.add({"detection-gain", 1.0, 20.0, 5.0,
			 "log error multiplied by this while a target is seen (thesis: 5)"},
			&detection_gain_);
	parameters_.add({"enlarge", 1.0, 4.0, 1.2,
			 "each target quad scaled about its centre by this before blurring"},
			&enlarge_);
	parameters_.add({"blur", 0.0, 2.0, 0.1,
			 "Gaussian σ of the mask, as a fraction of the enlarged quad's mean side"},
			&blur_);
	parameters_.add({"hold-frames", 0.0, 3600.0, 30.0,
			 "frames the setting is held after the last target is lost"},
			&hold_frames_);
	parameters_.add({"decay-frames", 0.0, 3600.0, 30.0,
			 "frames over which metering then returns from the mask to the whole frame"},
			&decay_frames_);
	parameters_.add({"working-width", 16.0, 4096.0, 320.0,
			 "width in pixels the frame is reduced to before masking"},
			&working_width_);
}

void DetectionFocusController::configure(const ExposureLimits &limits,
					 const ExposureSettings &start)
{
	MeanController::configure(limits, start);
	last_mask_.release();
	seen_ = false;
	frames_since_seen_ = 0;
}

/* The last mask D blended with a flat one: share 1 meters the target
 * region only, share 0 the whole frame. */
MeteringResult DetectionFocusController::meter_last_mask(const FrameContext &frame,
							 double mask_share)
{
	if (!make_working_image(*frame.image, static_cast<int>(working_width_), &work_) ||
	    work_.luma.size() != last_mask_.size())
		return frame.meter;
	last_mask_.convertTo(blended_, CV_32FC1, mask_share, 1.0 - mask_share);
	return meter_with_mask(work_.luma, blended_);
}

ControllerOutput DetectionFocusController::process(const FrameContext &frame)
{
	const bool have_targets = frame.targets && !frame.targets->empty() && frame.image;
	if (have_targets && make_working_image(*frame.image, static_cast<int>(working_width_), &work_)) {
		const TargetMaskShape shape{enlarge_, blur_};
		cv::Mat mask;
		cv::Rect support;
		if (draw_target_mask(*frame.targets, shape, work_.luma.cols, work_.luma.rows, &mask,
				     &support)) {
			const MeteringResult m = meter_with_mask(work_.luma, mask, support);
			if (m.weight > 0.0) {
				if (!seen_ || frames_since_seen_ > 0)
					reset_slope(); /* metering moved onto the target */
				last_mask_ = mask;
				seen_ = true;
				frames_since_seen_ = 0;
				return step(frame, m, detection_gain_);
			}
		}
	}

	if (!seen_)
		return MeanController::process(frame);

	frames_since_seen_++;
	const double hold = std::floor(hold_frames_);
	const double decay = std::floor(decay_frames_);
	const double since = static_cast<double>(frames_since_seen_);
	if (since <= hold) {
		ControllerOutput out;
		out.metric = meter_last_mask(frame, 1.0).mean;
		out.state = ControllerState::Locked;
		return out; /* no request: the camera keeps its setting */
	}
	if (since <= hold + decay) {
		const double share = 1.0 - (since - hold) / (decay + 1.0);
		return step(frame, meter_last_mask(frame, share), 1.0);
	}
	/* Back to the element's metering: forget the target. */
	seen_ = false;
	last_mask_.release();
	reset_slope();
	return MeanController::process(frame);
}

} /* namespace autoexposure */
