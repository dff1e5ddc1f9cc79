/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "detection_measure.h"

#include <cmath>

#include <opencv2/core.hpp>

namespace autoexposure::bench {

std::unique_ptr<DetectionMeasure> DetectionMeasure::create(const sim::TargetScript &target,
							   const sim::TargetPattern &pattern,
							   std::string *error)
{
	tags::TagDetectorOptions options;
	options.family = target.family();
	std::unique_ptr<DetectionMeasure> m(new DetectionMeasure());
	m->detector_ = tags::TagDetector::create(options, error);
	if (!m->detector_)
		return nullptr;
	m->target_ = target;
	m->border_inset_ = pattern.border_inset;
	return m;
}

std::vector<Column> DetectionMeasure::columns() const
{
	return {
		{"tag_frames_in_view", "", {}},
		{"tag_frames_detected", "", {}},
		{"detection_ratio", "detection ratio", printf_format("%.3f")},
		{"first_detected_frame", "first detected", printf_format("%.0f")},
		{"smallest_detected_tag_px2", "smallest tag px²", printf_format("%.0f")},
	};
}

void DetectionMeasure::begin_run(const RunInfo &info)
{
	(void)info;
	targets_.clear();
	in_view_ = 0;
	detected_ = 0;
	first_detected_ = -1;
	smallest_area_px2_ = 0.0;
}

void DetectionMeasure::observe(const FrameContext &frame, const ControllerOutput &output)
{
	(void)output;
	const ImageView &view = *frame.image;
	const int w = view.width, h = view.height;
	double truth[8];
	target_.corners(frame.frame, w, h, border_inset_, truth);
	bool in_view = true;
	for (int i = 0; i < 4; i++)
		in_view = in_view && truth[2 * i] >= 0.0 && truth[2 * i] <= w &&
			  truth[2 * i + 1] >= 0.0 && truth[2 * i + 1] <= h;

	const cv::Mat gray(h, w, CV_8UC1, const_cast<std::uint8_t *>(view.data),
			   static_cast<std::size_t>(view.stride_bytes));
	targets_.clear();
	bool found = false;
	for (const tags::TagDetection &d : detector_->detect(gray)) {
		if (d.id != target_.id())
			continue;
		targets_.push_back(d.to_target(w, h));
		if (!in_view)
			continue;
		if (!found && (detected_ == 0 || d.area_px2() < smallest_area_px2_))
			smallest_area_px2_ = d.area_px2();
		found = true;
	}
	if (!in_view)
		return;
	in_view_++;
	if (found) {
		detected_++;
		if (first_detected_ < 0)
			first_detected_ = static_cast<int>(frame.frame);
	}
}

void DetectionMeasure::fill(ResultTable *table) const
{
	table->set("tag_frames_in_view", in_view_);
	table->set("tag_frames_detected", detected_);
	table->set("detection_ratio", in_view_ ? static_cast<double>(detected_) / in_view_ : 0.0);
	if (first_detected_ >= 0) {
		table->set("first_detected_frame", first_detected_);
		table->set("smallest_detected_tag_px2", smallest_area_px2_);
	}
}

} /* namespace autoexposure::bench */
