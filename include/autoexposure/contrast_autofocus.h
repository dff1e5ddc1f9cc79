/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "autoexposure/controller.h"
#include "autoexposure/metrics/working_image.h"

namespace autoexposure {

/**
 * Contrast-detection autofocus, as a camera's AF does it (Nguyen & Jeon's
 * method 3 when wrapped around `mean`): hill climbing on a focus measure
 * while an exposure-only controller keeps driving exposure and gain.
 *
 * Focus measure: the Tenengrad (mean squared Sobel magnitude of the
 * working image) divided by the squared mean brightness, so that an
 * exposure change of the inner controller does not read as a focus change
 * (for a linear sensor both scale with the exposure squared).
 *
 * Search: once the inner controller has settled (Converged or Locked: the
 * measure is relative, and frames of a moving exposure differ more in noise
 * than in focus), a coarse pass over the whole range in steps of
 * initial-step × (focus range), as a camera's AF scans before it climbs
 * (a near-focus edge such as a bright window far away is a local maximum
 * a climb from one end stops at); then a climb from the best coarse
 * position, half a coarse step up first; a step that lowers the measure
 * reverses the direction and halves the step; the search ends when the step is below
 * min-step × range, and the best focus seen is held (Converged). Each step
 * is judged on the first frame TAKEN WITH its focus (FrameContext::taken_with,
 * match-tolerance × range); frames in flight repeat the request. Held, a
 * measure below (1 − refocus-drop) × the held reference for refocus-frames
 * frames in a row starts a new climb.
 *
 * The output passes exposure and gain through from the inner controller
 * (its request, else the frame's own) and carries this focus; state and
 * metric are the inner controller's while focus is held, Searching while
 * it climbs. Never a probe (a camera's AF hunts in the visible stream).
 * Tunables are the inner controller's plus af-* ones; the table is copied
 * at construction, so set parameters on the returned controller.
 */
class ContrastAutofocus : public Controller
{
public:
	explicit ContrastAutofocus(std::unique_ptr<Controller> exposure);

	const char *name() const override;
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override;
	ControllerOutput process(const FrameContext &frame) override;
	void set_target(double target) override;
	void set_response(const CameraResponse &response) override;

	/** Tenengrad / mean² of @p luma01 (CV_32F in [0,1]); 0 for a black or empty image. */
	static double focus_measure(const cv::Mat &luma01);

	const Controller &inner() const { return *inner_; }
	/** Climbs started so far (the first one included). */
	int searches() const { return searches_; }
	bool climbing() const { return mode_ == Mode::Coarse || mode_ == Mode::Climb; }
	/** The focus the climb holds or has found best so far. */
	double best_focus() const { return best_focus_; }

private:
	enum class Mode { Start, Coarse, Climb, Hold };

	void start_climb(double focus, double measure);
	int coarse_positions() const;
	double coarse_position(int index) const;

	std::unique_ptr<Controller> inner_;
	std::string name_;
	WorkingImage working_;
	ExposureLimits limits_;
	Mode mode_ = Mode::Start;
	int searches_ = 0;

	double step_ = 0.0;       /**< signed, focus units */
	int coarse_index_ = 0;
	double best_focus_ = 0.0;
	double best_measure_ = 0.0;
	double requested_focus_ = 0.0;
	bool pending_ = false;
	std::uint64_t pending_frame_ = 0;

	double reference_ = 0.0;
	int reference_frames_ = 0;
	int below_frames_ = 0;

	/* Tunables (af-* in the parameter table). */
	double working_width_ = 320.0;
	double initial_step_ = 0.125;
	double min_step_ = 0.01;
	double match_tolerance_ = 0.002;
	double refocus_drop_ = 0.3;
	double refocus_frames_ = 3.0;
};

/**
 * @p exposure (an exposure-only controller, e.g. `mean`) with contrast
 * autofocus driving the focus; nullptr for nullptr.
 */
std::unique_ptr<Controller> with_contrast_autofocus(std::unique_ptr<Controller> exposure);

} /* namespace autoexposure */
