/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

#include "autoexposure/mean_controller.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/target_mask.h"

namespace autoexposure {

/**
 * "Detection area focus" (thesis §3.3, ALGORITHMS.md §2): the mean
 * controller metering E = Σ D·I / Σ D over a mask D of the detected
 * targets (enlarged, Gaussian blurred), its log error multiplied by
 * `detection-gain` (the thesis' ×5) while a target is seen. When the
 * targets are lost it holds the setting for `hold-frames`, then blends the
 * last mask into the element's own metering over `decay-frames`. Without
 * detections it is the mean controller.
 */
class DetectionFocusController : public MeanController
{
public:
	DetectionFocusController();

	const char *name() const override { return "detection-focus"; }
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;

	/** The mask of the last frame with targets, at the working resolution (empty: none yet). */
	const cv::Mat &last_mask() const { return last_mask_; }

private:
	MeteringResult meter_last_mask(const FrameContext &frame, double mask_share);

	double detection_gain_ = 5.0;
	double enlarge_ = 1.2;
	double blur_ = 0.1;
	double hold_frames_ = 30.0;
	double decay_frames_ = 30.0;
	double working_width_ = 320.0;

	WorkingImage work_;
	cv::Mat last_mask_;
	cv::Mat blended_;
	bool seen_ = false;
	std::uint64_t frames_since_seen_ = 0;
};

} /* namespace autoexposure */
