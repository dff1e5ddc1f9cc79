/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "autoexposure/sim/target_script.h"
#include "autoexposure/tags/tag_detector.h"
#include "run_measure.h"

namespace autoexposure::bench {

/**
 * The AprilTag detector on every frame of a run (issue 4, thesis Table 4.5):
 * the detection ratio — frames with the scenario's tag found over frames
 * with it wholly in view — and the smallest detected tag area (the thesis'
 * DETECTION measure, smaller is better). The detections of each frame are
 * handed to the controller with the next one, as the apriltag element's
 * upstream event does (targets()).
 */
class DetectionMeasure : public RunMeasure
{
public:
	/** nullptr and *error when the detector cannot be made. */
	static std::unique_ptr<DetectionMeasure> create(const sim::TargetScript &target,
							const sim::TargetPattern &pattern,
							std::string *error);

	std::vector<Column> columns() const override;
	void begin_run(const RunInfo &info) override;
	void observe(const FrameContext &frame, const ControllerOutput &output) override;
	void fill(ResultTable *table) const override;

	/** What the detector found in the last frame, in fractions of the frame. */
	const TargetList *targets() const { return &targets_; }

private:
	DetectionMeasure() = default;

	sim::TargetScript target_;
	double border_inset_ = 0.0;
	std::unique_ptr<tags::TagDetector> detector_;
	TargetList targets_;
	int in_view_ = 0;
	int detected_ = 0;
	int first_detected_ = -1;
	double smallest_area_px2_ = 0.0;
};

} /* namespace autoexposure::bench */
